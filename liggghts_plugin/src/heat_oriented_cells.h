// fix heat/shells' orientation-resolved model (keyword cells): the outer
// shells split into cells fixed in the particle's body frame, which turns
// with the particle (physics: hearth::CellStep, hearth_oriented_update.h,
// hearth_oriented.h, hearth_sphere_cells.h).  Per atom ID_cells (the node
// temperatures) and ID_orientation (quaternion, rotation since the last
// update); ID_shells holds the shell means.
#ifndef LMP_HEAT_ORIENTED_CELLS_H
#define LMP_HEAT_ORIENTED_CELLS_H

#include "heat_particle_model.h"

namespace LAMMPS_NS {

class OrientedCells : public HeatParticleModel {
 public:
  OrientedCells(FixHeatShells *fix, const hearth::ThermalModel &model,
                const ParticleModelOptions &o);
  static const int kRestartValues = 3;  // cell count, cell shells, last conduction step

  void create_storage(const char *t0);
  void update_pointers();
  int mask() const;
  void setup(int nevery, double timestep, long long last_update_step);
  void final_integrate();
  void before_update(std::vector<double> *turns);
  int comm_values() const { return 1 + cells().cells() + 4; }
  void pack_comm(int n, const int *list, double *buf) const;
  void unpack_comm(int n, int first, const double *buf);
  int nodes() const { return cells().nodes(); }
  hearth::BedParticle particle(int i, double *row) const;
  void set_temperature(int i, double T);
  const double *node_temperatures(int i) const { return cellT_[i]; }
  void set_node_temperatures(int i, const double *T);
  int restart_tag() const { return -nshells_; }
  void write_restart(std::vector<double> &list) const;
  void read_restart(const double *values);
  void cell_dims(int &ncells, int &cell_shells) const;
  void describe(hearth::ContactsHeader &h) const;
  bool records_directions() const { return true; }
  int state_values() const { return nodes() + 4; }
  void state_row(int i, std::vector<double> &out) const;
  void state_info(hearth::ShellState &st) const;
  void state_from_row(const double *row, hearth::ShellState &st) const;

 private:
  hearth::CellStep &cells() const { return static_cast<hearth::CellStep &>(*step_); }
  int cell_every_;      // keyword cell_every (0: the default)
  int cell_every_now_;  // the same, as used (setup)
  int nevery_;          // the fix's thermal interval (setup)
  class FixPropertyAtom *fix_cells_, *fix_orient_;
  double **cellT_, **orient_;
};

}  // namespace LAMMPS_NS

#endif
