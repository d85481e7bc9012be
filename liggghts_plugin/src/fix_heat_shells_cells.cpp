// fix heat/shells, keyword cells: orientation-resolved particles (issue 18).
// The physics: hearth_oriented.h and hearth_sphere_cells.h; here the
// per-atom storage, the body frame and the loop over particles.
#include <cmath>

#include "atom.h"
#include "fix_heat_shells.h"
#include "fix_property_atom.h"
#include "update.h"

using namespace LAMMPS_NS;

namespace {
// Columns of the orientation property: the quaternion (w, x, y, z) and the
// rotation vector accumulated since the last thermal update [rad].
const int kQuat = 0, kTurn = 4, kOrientColumns = 7;
}  // namespace

void FixHeatShells::cells_post_create(const char *t0) {
  cells_id_ = std::string(id) + "_cells";
  orient_id_ = std::string(id) + "_orientation";
  // node temperatures (hearth::OrientedProperties::node): the inner shells one
  // value each, then the outer cell_shells shells' cells, shell-major: restartable
  const int nodes = (model_.nshells - ncell_shells_) + ncell_shells_ * ncells_;
  fix_cells_ = add_property_atom(cells_id_, true, std::vector<std::string>(nodes, t0), true,
                                 false);
  std::vector<std::string> q(kOrientColumns, "0");
  q[kQuat] = "1";  // body frame = space frame at the start
  fix_orient_ = add_property_atom(orient_id_, true, q, true, false);
}

// Every step: the rotation omega dt, summed (applied at the next update).
void FixHeatShells::final_integrate() {
  if (ncells_ == 0) return;
  update_pointers();
  const double dt = update->dt;
  double **omega = atom->omega;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    for (int d = 0; d < 3; d++) orient_[i][kTurn + d] += omega[i][d] * dt;
  }
}

// The accumulated rotations applied to the quaternions, as one rotation
// each: exact for a fixed axis, O(angle^2) otherwise (a few mrad per update
// of the default every 100 steps).
void FixHeatShells::apply_rotations() {
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    hearth::quat_advance(orient_[i] + kQuat, orient_[i] + kTurn, 1.0);
    for (int d = 0; d < 3; d++) orient_[i][kTurn + d] = 0.0;
  }
}

int FixHeatShells::contact_cell(int i, const double *to_contact) const {
  double body[3];
  hearth::space_to_body(orient_[i] + kQuat, to_contact, body);
  return cells_->cell_of(body[0], body[1], body[2]);
}

int FixHeatShells::surface_offset() const {
  return (model_.nshells - ncell_shells_) + (ncell_shells_ - 1) * ncells_;
}

int FixHeatShells::cells_pack_comm(int n, int *list, double *buf) const {
  const int surface = surface_offset();
  int m = 0;
  for (int k = 0; k < n; k++) {
    const int i = list[k];
    buf[m++] = shells_[i][model_.nshells - 1];
    for (int c = 0; c < ncells_; c++) buf[m++] = cellT_[i][surface + c];
    for (int d = 0; d < 4; d++) buf[m++] = orient_[i][kQuat + d];
  }
  return comm_forward;
}

void FixHeatShells::cells_unpack_comm(int n, int first, const double *buf) {
  const int surface = surface_offset();
  int m = 0;
  for (int k = 0; k < n; k++) {
    const int i = first + k;
    shells_[i][model_.nshells - 1] = buf[m++];
    for (int c = 0; c < ncells_; c++) cellT_[i][surface + c] = buf[m++];
    for (int d = 0; d < 4; d++) orient_[i][kQuat + d] = buf[m++];
  }
}

// The thermal step of every particle with cells: its wall contacts into the
// cells under them, the pair flows of thermal_update per cell, the loss
// spread evenly over the surface cells (hearth::oriented_source_step); every
// cell_every updates the conduction inside (hearth::oriented_conduct); the ledger booked from each
// source's exact heat (the source step's time integrals); the shell
// means kept in the radial model's per-atom array (f_Temp, the outputs).
void FixHeatShells::cells_thermal_update(double dt, double g_loss) {
  const int nlocal = atom->nlocal;
  const int n = model_.nshells, N = ncells_;
  const int nwall = static_cast<int>(walls_.size());
  const int *mask = atom->mask;
  const int *type = atom->type;
  wall_g_.assign(2 * nwall, 0.0);
  double *g_solid = wall_g_.data(), *g_gas = wall_g_.data() + nwall;
  cell_Tdt_.resize(N);
  // the conduction inside the particles: every cell_every updates, over the time since it last ran
  double conduct_dt = 0.0;
  const bigint now = update->ntimestep;
  if (now - last_conduct_step_ >= static_cast<bigint>(cell_every_now_) * nevery) {
    conduct_dt = static_cast<double>(now - last_conduct_step_) * update->dt;
    last_conduct_step_ = now;
  }
  typedef hearth::EnergyLedger E;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    if (type[i] != oprops_type_ || atom->radius[i] != oprops_radius_ ||
        atom->rmass[i] != oprops_mass_) {
      const hearth::Material &mat = model_.material[type[i]];
      hearth::oriented_properties(*cells_, n, ncell_shells_, atom->radius[i], atom->rmass[i],
                                  mat.cp, mat.lambda, oprops_);
      cell_work_.resize(oprops_.nodes());
      oprops_type_ = type[i];
      oprops_radius_ = atom->radius[i];
      oprops_mass_ = atom->rmass[i];
    }
    cell_contacts_.clear();
    int nwc = 0;
    sample_wall_contacts(i, g_solid, g_gas, nwc);
    for (int w = 0; w < nwall; w++) stats_[hearth::STAT_WALL_CONDUCTANCE] += g_solid[w] + g_gas[w];
    stats_[hearth::STAT_WALL_CONTACTS] += nwc;

    cell_src_.reset(N);
    for (size_t k = 0; k < cell_contacts_.size(); k++) {
      const CellContact &c = cell_contacts_[k];
      const double g = c.solid + c.gas;
      cell_src_.g[c.cell] += g;
      cell_src_.s[c.cell] += g * model_.walls[c.wall].temperature;
    }
    const double g_loss_cell = g_loss / N;
    for (int c = 0; c < N; c++) {
      cell_src_.g[c] += g_loss_cell;
      cell_src_.s[c] += g_loss_cell * model_.T_ambient;
      cell_src_.q[c] = cell_pp_solid_[i * N + c] + cell_pp_gas_[i * N + c];
    }
    double *T = cellT_[i];
    // the stored heat before and after, over the nodes the step changes
    const double E_old = conduct_dt > 0.0 ? hearth::oriented_energy(oprops_, T)
                                          : hearth::surface_energy(oprops_, T);
    for (int c = 0; c < N; c++) cell_Tdt_[c] = 0.0;
    // the sources; the conduction (energy-conserving) at its own interval
    hearth::oriented_source_step(oprops_, cell_src_, dt, T, cell_Tdt_.data());
    if (conduct_dt > 0.0) hearth::oriented_conduct(oprops_, conduct_dt, T, cell_work_.data());
    const double E_new = conduct_dt > 0.0 ? hearth::oriented_energy(oprops_, T)
                                          : hearth::surface_energy(oprops_, T);

    // what each source delivered, exactly (its conductance is fixed over the step)
    double *row = flows_[i];
    for (int w = 0; w < 2 * nwall; w++) row[w] = 0.0;
    for (size_t k = 0; k < cell_contacts_.size(); k++) {
      const CellContact &c = cell_contacts_[k];
      const double drive = model_.walls[c.wall].temperature * dt - cell_Tdt_[c.cell];  // [K s]
      ledger_.wall[c.wall] += (c.solid + c.gas) * drive;
      ledger_.slot[E::WALL_SOLID] += c.solid * drive;
      ledger_.slot[E::WALL_GAS] += c.gas * drive;
      row[2 * c.wall] += c.solid * drive / dt;
      row[2 * c.wall + 1] += c.gas * drive / dt;
    }
    double loss = 0.0, pp = 0.0;
    for (int c = 0; c < N; c++) {
      loss += g_loss_cell * (cell_Tdt_[c] - model_.T_ambient * dt);
      pp += cell_src_.q[c] * dt;
    }
    ledger_.slot[E::LOSS] += loss;
    ledger_.slot[E::PP_NET] += pp;
    ledger_.slot[E::STORED] += E_new - E_old;
    row[hearth::flow_column(nwall, hearth::FLOW_PP_SOLID)] = pair_flows_.solid[i];
    row[hearth::flow_column(nwall, hearth::FLOW_PP_GAS)] = pair_flows_.gas[i];
    row[hearth::flow_column(nwall, hearth::FLOW_LOSS)] = loss / dt;
    row[hearth::flow_column(nwall, hearth::FLOW_WALL_CONTACTS)] = nwc;
    row[hearth::flow_column(nwall, hearth::FLOW_PAIR_CONTACTS)] = pair_flows_.count[i];
    // the shell means (the outputs); between conduction steps only the surface's change
    for (int k = conduct_dt > 0.0 ? 0 : n - 1; k < n; k++)
      shells_[i][k] = hearth::shell_mean(oprops_, T, k);
  }
}
