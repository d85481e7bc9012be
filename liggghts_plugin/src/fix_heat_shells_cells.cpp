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
  fix_cells_ = add_property_atom(cells_id_, true, std::vector<std::string>(cell_nodes(), t0),
                                 true, false);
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
    if (recording_now_) {   // the replay turns its particles by the same rotations
      rec_turn_.push_back(atom->tag[i]);
      rec_turn_.insert(rec_turn_.end(), orient_[i] + kTurn, orient_[i] + kTurn + 3);
    }
    hearth::quat_advance(orient_[i] + kQuat, orient_[i] + kTurn, 1.0);
    for (int d = 0; d < 3; d++) orient_[i][kTurn + d] = 0.0;
  }
}

int FixHeatShells::contact_cell(int i, const double *to_contact) const {
  return hearth::contact_cell_of(*cells_, orient_[i] + kQuat, to_contact);
}

int FixHeatShells::cell_nodes() const {
  return ncells_ > 0 ? (model_.nshells - ncell_shells_) + ncell_shells_ * ncells_ : 0;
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

// The network of atom i's kind (type, radius, mass) in oprops_, kept while
// the next atom is of the same kind.
void FixHeatShells::cells_properties(int i) {
  const int *type = atom->type;
  if (type[i] == oprops_type_ && atom->radius[i] == oprops_radius_ &&
      atom->rmass[i] == oprops_mass_)
    return;
  const hearth::Material &mat = model_.material[type[i]];
  hearth::oriented_properties(*cells_, model_.nshells, ncell_shells_, atom->radius[i],
                              atom->rmass[i], mat.cp, mat.lambda, oprops_);
  oprops_type_ = type[i];
  oprops_radius_ = atom->radius[i];
  oprops_mass_ = atom->rmass[i];
}

// The thermal step of every particle with cells: its wall contacts into the
// cells under them, the pair flows of thermal_update per cell
// (hearth::cells_particle_update, shared with hearth-replay); the conduction
// inside every cell_every updates, over the time since it last ran.
void FixHeatShells::cells_thermal_update(double dt) {
  const int nlocal = atom->nlocal;
  const int N = ncells_;
  const int nwall = static_cast<int>(walls_.size());
  const int *mask = atom->mask;
  wall_g_.assign(2 * nwall, 0.0);
  double *g_solid = wall_g_.data(), *g_gas = wall_g_.data() + nwall;
  long long last = last_conduct_step_;
  const double conduct_dt = hearth::conduction_due(
      update->ntimestep, last, static_cast<long long>(cell_every_now_) * nevery, update->dt);
  last_conduct_step_ = last;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    cells_properties(i);
    cell_contacts_.clear();
    int nwc = 0;
    sample_wall_contacts(i, g_solid, g_gas, nwc);
    for (int w = 0; w < nwall; w++) stats_[hearth::STAT_WALL_CONDUCTANCE] += g_solid[w] + g_gas[w];
    stats_[hearth::STAT_WALL_CONTACTS] += nwc;
    hearth::cells_particle_update(model_, oprops_, dt, conduct_dt, cell_contacts_,
                                  &cell_pp_solid_[static_cast<size_t>(i) * N],
                                  &cell_pp_gas_[static_cast<size_t>(i) * N], pair_flows_.solid[i],
                                  pair_flows_.gas[i], pair_flows_.count[i], loss_share_[i],
                                  cellT_[i], shells_[i], flows_[i], ledger_, cell_scratch_);
  }
}
