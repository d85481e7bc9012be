// fix heat/shells, keyword cells: orientation-resolved particles.  The
// physics is hearth::CellStep (hearth_bed_step.h); here the per-atom
// storage, the body frame's rotation, communication, restart and recording.
#include "heat_oriented_cells.h"

#include "atom.h"
#include "error.h"
#include "fix.h"
#include "fix_heat_shells.h"
#include "fix_property_atom.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
// Columns of the orientation property: the quaternion (w, x, y, z) and the
// rotation vector accumulated since the last thermal update [rad].
const int kQuat = 0, kTurn = 4, kOrientColumns = 7;
// By default the conduction inside a particle runs every as many thermal
// updates as fit in 30 ms (the sources every update): 10 at every 100 and 2
// at the cells' default every 500 (x 3e-5 s), against the surface cell's own conduction time
// of about 10 s (hearth_oriented.h).
const double kDefaultCellConductionInterval = 0.03;  // s
}  // namespace

OrientedCells::OrientedCells(FixHeatShells *fix, const hearth::ThermalModel &model,
                             const ParticleModelOptions &o)
    : HeatParticleModel(fix, model, new hearth::CellStep(model, o.ncells, o.cell_shells)),
      cell_every_(o.cell_every),
      cell_every_now_(1),
      nevery_(1),
      fix_cells_(NULL),
      fix_orient_(NULL),
      cellT_(NULL),
      orient_(NULL) {
  cells().last_conduct = -1;
}

void OrientedCells::create_storage(const char *t0) {
  // node temperatures (hearth::OrientedProperties::node): the inner shells one
  // value each, then the outer cell_shells shells' cells, shell-major: restartable
  fix_cells_ = fix_->add_property_atom(std::string(fix_->id) + "_cells", true,
                                       std::vector<std::string>(nodes(), t0), true, false);
  std::vector<std::string> q(kOrientColumns, "0");
  q[kQuat] = "1";  // body frame = space frame at the start
  fix_orient_ =
      fix_->add_property_atom(std::string(fix_->id) + "_orientation", true, q, true, false);
}

void OrientedCells::update_pointers() {
  HeatParticleModel::update_pointers();
  cellT_ = fix_cells_->array_atom;
  orient_ = fix_orient_->array_atom;
}

// the rotation of every step is accumulated for the orientation
int OrientedCells::mask() const { return FINAL_INTEGRATE; }

// cell_every given, or the default: the updates that fit in 30 ms; a
// conduction phase not restarted starts at the last update
void OrientedCells::setup(int nevery, double timestep, long long last_update_step) {
  const int fit = static_cast<int>(kDefaultCellConductionInterval / (nevery * timestep) + 1e-9);
  cell_every_now_ = cell_every_ > 0 ? cell_every_ : (fit > 1 ? fit : 1);
  nevery_ = nevery;
  cells().interval = static_cast<long long>(cell_every_now_) * nevery;
  long long &last = cells().last_conduct;
  if (last < 0 || last > update->ntimestep) last = last_update_step;
}

// Every step: the rotation omega dt, summed (applied at the next update).
// LAMMPS' per-atom 2-d arrays are one block each, so the loop runs over them
// flat, not by row pointers (the rows' addresses checked).
void OrientedCells::final_integrate() {
  update_pointers();
  const int n = atom->nlocal;
  if (n == 0) return;
  const double dt = update->dt;
  double **omega = atom->omega;
  const int *mask = atom->mask;
  const int bit = fix_->groupbit;
  const bool flat = orient_[n - 1] == orient_[0] + (n - 1) * kOrientColumns &&
                    omega[n - 1] == omega[0] + 3 * (n - 1);
  if (!flat)  // memory->create/grow give one block; anything else is a bug here
    error->one(FLERR,
               "fix heat/shells cells: per-atom arrays omega/orientation are not one block each");
  const double *w = omega[0];
  double *turn = orient_[0] + kTurn;
  for (int i = 0; i < n; i++, turn += kOrientColumns, w += 3) {
    if (!(mask[i] & bit)) continue;
    turn[0] += w[0] * dt;
    turn[1] += w[1] * dt;
    turn[2] += w[2] * dt;
  }
}

// The accumulated rotations applied to the quaternions, as one rotation
// each: exact for a fixed axis, O(angle^2) otherwise (a few mrad per update
// of the default every 100 steps).
void OrientedCells::before_update(std::vector<double> *turns) {
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & fix_->groupbit)) continue;
    if (turns) {  // the replay turns its particles by the same rotations
      turns->push_back(atom->tag[i]);
      turns->insert(turns->end(), orient_[i] + kTurn, orient_[i] + kTurn + 3);
    }
    hearth::quat_advance(orient_[i] + kQuat, orient_[i] + kTurn, 1.0);
    for (int d = 0; d < 3; d++) orient_[i][kTurn + d] = 0.0;
  }
}

void OrientedCells::pack_comm(int n, const int *list, double *buf) const {
  const int surface = cells().surface(), nc = cells().cells();
  int m = 0;
  for (int k = 0; k < n; k++) {
    const int i = list[k];
    buf[m++] = shells_[i][nshells_ - 1];
    for (int c = 0; c < nc; c++) buf[m++] = cellT_[i][surface + c];
    for (int d = 0; d < 4; d++) buf[m++] = orient_[i][kQuat + d];
  }
}

void OrientedCells::unpack_comm(int n, int first, const double *buf) {
  const int surface = cells().surface(), nc = cells().cells();
  int m = 0;
  for (int k = 0; k < n; k++) {
    const int i = first + k;
    shells_[i][nshells_ - 1] = buf[m++];
    for (int c = 0; c < nc; c++) cellT_[i][surface + c] = buf[m++];
    for (int d = 0; d < 4; d++) orient_[i][kQuat + d] = buf[m++];
  }
}

hearth::BedParticle OrientedCells::particle(int i, double *row) const {
  const hearth::BedParticle p = {atom->type[i],
                                 atom->radius[i],
                                 atom->rmass[i],
                                 shells_[i],
                                 cellT_[i],
                                 orient_[i] + kQuat,
                                 row};
  return p;
}

void OrientedCells::set_temperature(int i, double T) {
  HeatParticleModel::set_temperature(i, T);
  const int nodes = this->nodes();
  for (int k = 0; k < nodes; k++) cellT_[i][k] = T;
}

// the cells' nodes in the body frame; the orientation stays the atom's own
void OrientedCells::set_node_temperatures(int i, const double *T) {
  const int nodes = this->nodes();
  for (int k = 0; k < nodes; k++) cellT_[i][k] = T[k];
}

void OrientedCells::write_restart(std::vector<double> &list) const {
  list.push_back(cells().cells());
  list.push_back(cells().cell_shells());
  list.push_back(static_cast<double>(cells().last_conduct));  // the conduction's phase
}

void OrientedCells::read_restart(const double *values) {
  cells().last_conduct = static_cast<long long>(values[2]);
}

void OrientedCells::cell_dims(int &ncells, int &cell_shells) const {
  ncells = cells().cells();
  cell_shells = cells().cell_shells();
}

void OrientedCells::describe(hearth::ContactsHeader &h) const {
  h.ncells = cells().cells();
  h.ncell_shells = cells().cell_shells();
  h.conduct_interval = static_cast<int64_t>(cell_every_now_) * nevery_;
}

void OrientedCells::state_row(int i, std::vector<double> &out) const {
  out.insert(out.end(), cellT_[i], cellT_[i] + nodes());
  out.insert(out.end(), orient_[i], orient_[i] + 4);
}

void OrientedCells::state_info(hearth::ShellState &st) const {
  st.nodes = nodes();
  st.last_conduct_step = cells().last_conduct;
}

void OrientedCells::state_from_row(const double *row, hearth::ShellState &st) const {
  const int nodes = this->nodes();
  st.cellT.insert(st.cellT.end(), row, row + nodes);
  st.q.insert(st.q.end(), row + nodes, row + nodes + 4);
}
