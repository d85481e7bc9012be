// fix heat/shells: what both particle models share (the shells property,
// the surface temperature's communication) and the choice between them.
#include "heat_particle_model.h"

#include "atom.h"
#include "fix_heat_shells.h"
#include "fix_property_atom.h"
#include "heat_oriented_cells.h"
#include "heat_radial_shells.h"

using namespace LAMMPS_NS;

HeatParticleModel *HeatParticleModel::create(FixHeatShells *fix, const hearth::ThermalModel &model,
                                             const ParticleModelOptions &o) {
  if (o.ncells > 0) return new OrientedCells(fix, model, o);
  return new RadialShells(fix, model);
}

HeatParticleModel::HeatParticleModel(FixHeatShells *fix, const hearth::ThermalModel &model,
                                     hearth::ParticleStep *step)
    : Pointers(fix->lammps()),
      fix_(fix),
      model_(model),
      nshells_(model.nshells),
      step_(step),
      fix_shells_(NULL),
      shells_(NULL) {}

// Shell temperatures, inner (column 1) to surface (column N): restartable.
void HeatParticleModel::create_shells(const char *t0) {
  fix_shells_ = fix_->add_property_atom(std::string(fix_->id) + "_shells", true,
                                        std::vector<std::string>(nshells_, t0), true, false);
}

void HeatParticleModel::update_pointers() { shells_ = fix_shells_->array_atom; }

void HeatParticleModel::pack_comm(int n, const int *list, double *buf) const {
  for (int i = 0; i < n; i++) buf[i] = shells_[list[i]][nshells_ - 1];
}

void HeatParticleModel::unpack_comm(int n, int first, const double *buf) {
  for (int i = 0; i < n; i++) shells_[first + i][nshells_ - 1] = buf[i];
}

hearth::BedParticle HeatParticleModel::particle(int i, double *row) const {
  const hearth::BedParticle p = {
      atom->type[i], atom->radius[i], atom->rmass[i], shells_[i], NULL, NULL, row};
  return p;
}

double HeatParticleModel::mean_temperature(int i) const {
  return hearth::shell_mean_temperature(nshells_, shells_[i]);
}

void HeatParticleModel::set_temperature(int i, double T) {
  for (int k = 0; k < nshells_; k++) shells_[i][k] = T;
}

void HeatParticleModel::thermal_state(int i, double *out) const {
  for (int k = 0; k < nshells_; k++) out[k] = shells_[i][k];
  const double *nodes = node_temperatures(i);
  for (int k = 0; k < this->nodes(); k++) out[nshells_ + k] = nodes[k];
}

void HeatParticleModel::set_thermal_state(int i, const double *in) {
  for (int k = 0; k < nshells_; k++) shells_[i][k] = in[k];
  if (nodes() > 0) set_node_temperatures(i, in + nshells_);
}

// The layout of either model: the radial model writes nothing after the
// step; the cell model marks itself by a negative shell count and writes its
// cell count, cell shells and last conduction step.
void HeatParticleModel::decode_restart(int tag, const double *values, int &nshells, int &ncells,
                                       int &cell_shells, int &nvalues) {
  nshells = tag < 0 ? -tag : tag;
  ncells = tag < 0 ? static_cast<int>(values[0]) : 0;
  cell_shells = tag < 0 ? static_cast<int>(values[1]) : 0;
  nvalues = tag < 0 ? OrientedCells::kRestartValues : 0;
}
