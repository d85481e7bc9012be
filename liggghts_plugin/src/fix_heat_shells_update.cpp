// fix heat/shells: one thermal update (the loop over particle pairs and wall
// contacts, the shell step of every particle) and the global outputs.
#include <cmath>

#include "atom.h"
#include "comm.h"
#include "fix_contact_history_mesh.h"
#include "fix_heat_shells.h"
#include "fix_mesh_surface.h"
#include "force.h"
#include "neigh_list.h"
#include "fix_wall_gran.h"
#include "pair.h"
#include "primitive_wall.h"
#include "tri_mesh.h"
#include "update.h"

using namespace LAMMPS_NS;

/* ---------------------------------------------------------------------- */

// Conductances of particle i's current wall contacts, per wall, split into
// H_c and H_g (switches applied).  Contacts are those LIGGGHTS' wall fix
// resolved this step: for a mesh, its contact history after its own
// edge/corner/coplanar de-duplication; for a primitive wall, the same signed
// distance fix wall/gran computes.  While recording, each contact's normal
// force is kept for the replay.
void FixHeatShells::sample_wall_contacts(int i, double *g_solid, double *g_gas,
                                         int &ncontacts) {
  const double r = atom->radius[i];
  double *xi = atom->x[i];
  const int nwall = static_cast<int>(walls_.size());
  for (int w = 0; w < nwall; w++) g_solid[w] = g_gas[w] = 0.0;
  for (int w = 0; w < nwall; w++) {
    if (walls_[w].primitive) {
      // a primitive's zones are consecutive walls: sample it once, at its first
      if (w == 0 || walls_[w - 1].primitive != walls_[w].primitive)
        sample_primitive_contact(i, w, g_solid, g_gas, ncontacts);
      continue;
    }
    FixContactHistoryMesh *hist = walls_[w].mesh->contactHistory();
    TriMesh *mesh = walls_[w].mesh->triMesh();
    const int slots = hist->nneighs(i);
    if (hist->n_partner(i) == 0) continue;
    for (int s = 0; s < slots; s++) {
      const int id_tri = hist->partner(i, s);
      if (id_tri < 0) continue;
      const int itri = mesh->map(id_tri, 0);
      if (itri < 0) continue;
      double delta[3];
      int barysign;
      const double dist = mesh->resolveTriSphereContact(i, itri, r, xi, delta, barysign);
      if (dist >= 0.0) continue;  // not overlapping
      add_wall_contact(i, w, -dist, delta, g_solid, g_gas, ncontacts);
    }
  }
}

// One primitive wall (walls first .. of its zones): fix wall/gran's signed
// distance (PrimitiveWall::resolveContact, negative when overlapping), the
// zone by the height of the contact point.
void FixHeatShells::sample_primitive_contact(int i, int first, double *g_solid,
                                             double *g_gas, int &ncontacts) {
  FixWallGran *fix = walls_[first].primitive;
  if (!(atom->mask[i] & fix->groupbit)) return;
  PrimitiveWall *pw = fix->primitiveWall();
  double *xi = atom->x[i];
  double delta[3] = {0.0, 0.0, 0.0};
  const double dist = pw->resolveContact(xi, atom->radius[i], delta);
  if (dist >= 0.0) return;
  const double z_contact = xi[2] + delta[2];
  int w = first;
  const int nwall = static_cast<int>(walls_.size());
  while (w + 1 < nwall && walls_[w + 1].primitive == fix && z_contact >= walls_[w].z_high) w++;
  const double R = model_.walls[w].radius;
  if (R != 0.0) {
    // a cylinder: the particle's side must match the curvature's sign
    double radial[3];
    const bool inside = pw->calcRadialDistance(xi, radial) < std::fabs(R);
    if (inside != (R < 0.0)) {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "particle %d touches primitive cylinder '%s' from the %s, but its "
                    "curvature is %s (radius %g m); give wall_curvature %s %g",
                    atom->tag[i], fix->id, inside ? "inside" : "outside",
                    R < 0.0 ? "concave" : "convex", R, fix->id, -R);
      error->one(FLERR, msg);
    }
  }
  add_wall_contact(i, w, -dist, delta, g_solid, g_gas, ncontacts);
}

// One contact of particle i with wall w at overlap delta [m]: the elastic
// normal force F_n = k_n delta (conventions 3).  to_contact: from the
// particle's centre towards the contact point (LIGGGHTS' delta of both
// contact kinds), the cell it enters with cells.
void FixHeatShells::add_wall_contact(int i, int w, double delta, const double *to_contact,
                                     double *g_solid, double *g_gas, int &ncontacts) {
  const double F_n = model_.kn[atom->type[i]][model_.walls[w].type] * delta;
  ncontacts++;
  if (recording_now_) {
    hearth::WallContactEntry e = {atom->tag[i], static_cast<int32_t>(w), F_n};
    rec_walls_.push_back(e);
    if (ncells_ > 0) push_direction(rec_wall_u_, to_contact, 1.0);
  }
  const hearth::ContactConductance h =
      model_.wall_contact(atom->type[i], atom->radius[i], w, F_n);
  g_solid[w] += h.solid;
  g_gas[w] += h.gas;
  if (ncells_ > 0) {
    hearth::CellContact c = {contact_cell(i, to_contact), w, h.solid, h.gas};
    cell_contacts_.push_back(c);
  }
}

// The group's particles and, with heat_loss_share exposed, how many of them
// no particle covers (one reduction for both).
void FixHeatShells::count_exposed(bool exposure, long &n_particles, long &n_exposed) const {
  long local[2] = {0, 0}, total[2];
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    local[0]++;
    if (exposure && !covered_[i]) local[1]++;
  }
  MPI_Allreduce(local, total, 2, MPI_LONG, MPI_SUM, world);
  n_particles = total[0];
  n_exposed = exposure ? total[1] : total[0];
}

// The unit vector sign * v / |v| as three floats (the replay's contact directions).
void FixHeatShells::push_direction(std::vector<float> &out, const double *v, double sign) {
  const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  for (int d = 0; d < 3; d++) out.push_back(static_cast<float>(sign * v[d] / norm));
}

void FixHeatShells::thermal_update(double dt) {
  update_pointers();
  const int nlocal = atom->nlocal;
  const int n = model_.nshells;
  const int *mask = atom->mask;
  const int *type = atom->type;
  const int *tag = atom->tag;
  const double *radius = atom->radius;
  const bigint now = update->ntimestep;
  // this update belongs to the recorded window (record_start_, record_end_]
  recording_now_ = recording_now_ && now > record_start_ && now <= record_end_;
  rec_walls_.clear();
  rec_pairs_.clear();
  rec_wall_u_.clear();
  rec_pair_u_.clear();
  rec_turn_.clear();

  feed_before_update();          // joined at the feed temperature, before their ghosts go out
  if (ncells_ > 0) apply_rotations();
  comm->forward_comm_fix(this);  // surface temperatures (cells, orientations) of ghost atoms

  pair_flows_.reset(nlocal);
  const bool exposure = model_.loss_exposed_only;
  if (exposure) covered_.assign(nlocal, 0);
  if (ncells_ > 0) {
    cell_pp_solid_.assign(static_cast<size_t>(nlocal) * ncells_, 0.0);
    cell_pp_gas_.assign(static_cast<size_t>(nlocal) * ncells_, 0.0);
  }

  // Particle-particle exchange (hearth::add_pair_flow).
  double gross = 0.0;
  for (int k = 0; k < hearth::CONTACT_STATS; k++) stats_[k] = 0.0;
  if (model_.particle_particle || recording_now_ || exposure) {
    NeighList *list = force->pair->list;
    double **x = atom->x;
    for (int ii = 0; ii < list->inum; ii++) {
      const int i = list->ilist[ii];
      if (!(mask[i] & groupbit)) continue;
      const int *jlist = list->firstneigh[i];
      for (int jj = 0; jj < list->numneigh[i]; jj++) {
        const int j = jlist[jj] & NEIGHMASK;
        if (!(mask[j] & groupbit)) continue;
        const double dx = x[i][0] - x[j][0], dy = x[i][1] - x[j][1],
                     dz = x[i][2] - x[j][2];
        const double rsq = dx * dx + dy * dy + dz * dz;
        const double radsum = radius[i] + radius[j];
        if (rsq >= radsum * radsum) continue;
        const double F_n = model_.kn[type[i]][type[j]] * (radsum - std::sqrt(rsq));
        const double ij[3] = {-dx, -dy, -dz};   // from i towards j
        // a pair with a ghost partner is seen by both processes: record it once
        if (recording_now_ && (j < nlocal || tag[i] < tag[j])) {
          hearth::PairContactEntry e = {std::min(tag[i], tag[j]), std::max(tag[i], tag[j]), F_n};
          rec_pairs_.push_back(e);
          // the direction from the lower tag to the higher
          if (ncells_ > 0) push_direction(rec_pair_u_, ij, tag[i] < tag[j] ? 1.0 : -1.0);
        }
        if (exposure) {   // who lies on whom (hearth::covers)
          if (hearth::covers(-dz, radius[i], radius[j])) covered_[i] = 1;
          if (j < nlocal && hearth::covers(dz, radius[j], radius[i])) covered_[j] = 1;
        }
        if (!model_.particle_particle) continue;
        const hearth::ContactConductance h =
            model_.pair_contact(type[i], type[j], radius[i], radius[j], F_n);
        double q;
        if (ncells_ > 0) {
          // each side's surface cell under the contact point, from its own body frame
          const double ji[3] = {dx, dy, dz};
          const int ci = contact_cell(i, ij), cj = contact_cell(j, ji);
          const int surface = surface_offset();
          q = hearth::add_cell_pair_flow(h, cellT_[i][surface + ci], cellT_[j][surface + cj], i,
                                         ci, j, cj, j < nlocal, ncells_, cell_pp_solid_.data(),
                                         cell_pp_gas_.data(), pair_flows_);
        } else {
          q = hearth::add_pair_flow(h, shells_[i][n - 1], shells_[j][n - 1], i, j, j < nlocal,
                                    pair_flows_);
        }
        const double share = j < nlocal ? 1.0 : 0.5;  // a ghost pair is seen twice
        stats_[hearth::STAT_PAIR_CONDUCTANCE] += share * h.total();
        stats_[hearth::STAT_PAIR_CONTACTS] += share;
        double g = 0.5 * q * dt;
        if (j < nlocal) g *= 2.0;
        gross += g;
      }
    }
  }
  ledger_.slot[hearth::EnergyLedger::PP_GROSS] += gross;

  // the loss: alpha*A over all particles, or over the exposed ones only
  long n_particles = 0, n_exposed = 0;
  if (model_.alpha_A > 0.0) count_exposed(exposure, n_particles, n_exposed);
  loss_share_.assign(nlocal, 0.0);
  for (int i = 0; i < nlocal; i++)
    if (mask[i] & groupbit)
      loss_share_[i] = model_.loss_conductance(n_particles, n_exposed, exposure && covered_[i]);
  if (ncells_ > 0) {
    cells_thermal_update(dt);
  } else {
    radial_thermal_update(dt);
  }
  feed_after_update();
  ledger_dirty_ = true;
  export_temperature();
}

// The shell step of every particle with the radial model.
void FixHeatShells::radial_thermal_update(double dt) {
  const int nlocal = atom->nlocal;
  const int nwall = static_cast<int>(walls_.size());
  const int *mask = atom->mask;
  const int *type = atom->type;
  const double *radius = atom->radius;
  const double *rmass = atom->rmass;
  wall_g_.assign(2 * nwall, 0.0);
  double *g_solid = wall_g_.data(), *g_gas = wall_g_.data() + nwall;

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    int nwc = 0;
    sample_wall_contacts(i, g_solid, g_gas, nwc);
    for (int w = 0; w < nwall; w++) stats_[hearth::STAT_WALL_CONDUCTANCE] += g_solid[w] + g_gas[w];
    stats_[hearth::STAT_WALL_CONTACTS] += nwc;
    hearth::particle_update(model_, dt, type[i], radius[i], rmass[i], g_solid, g_gas,
                            pair_flows_.solid[i], pair_flows_.gas[i], loss_share_[i], nwc,
                            pair_flows_.count[i], shells_[i], flows_[i], ledger_, scratch_);
  }
}

/* ---------------------------------------------------------------------- */

double FixHeatShells::compute_scalar() {
  update_pointers();  // per-atom arrays move when atoms migrate or grow
  double local[2] = {0.0, 0.0}, total[2];
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) {
      local[0] += shells_[i][model_.nshells - 1];
      local[1] += 1.0;
    }
  MPI_Allreduce(local, total, 2, MPI_DOUBLE, MPI_SUM, world);
  return total[1] > 0 ? total[0] / total[1] : 0.0;
}

// Global ledger totals: walls 0..M-1, then the EnergyLedger slots, then the
// contact statistics of the last update (not cumulative).  Reduced once per
// thermal update (all ranks call the outputs collectively), not once per
// vector element.
const std::vector<double> &FixHeatShells::ledger_totals() {
  if (!ledger_dirty_) return ledger_total_;
  std::vector<double> local = ledger_.flat();
  local.insert(local.end(), stats_, stats_ + hearth::CONTACT_STATS);
  ledger_total_.assign(local.size(), 0.0);
  MPI_Allreduce(const_cast<double *>(local.data()), ledger_total_.data(),
                static_cast<int>(local.size()), MPI_DOUBLE, MPI_SUM, world);
  ledger_dirty_ = false;
  return ledger_total_;
}

// The global vector, laid out in hearth_outputs.def: per wall, the ledger
// columns, the contact statistics.
double FixHeatShells::compute_vector(int index) {
  const int nwall = static_cast<int>(walls_.size());
  const std::vector<double> &total = ledger_totals();
  if (index < nwall) return total[index];
  if (index < nwall + hearth::LEDGER_COLUMNS) {
    hearth::EnergyLedger global(nwall);
    global.assign(total.data(), nwall);
    return hearth::ledger_value(global, index - nwall);
  }
  return total[hearth::EnergyLedger::size(nwall) + index - nwall - hearth::LEDGER_COLUMNS];
}
