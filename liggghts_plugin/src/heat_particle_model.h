// The particle model of fix heat/shells, behind one small interface: the
// per-atom temperatures it keeps (LIGGGHTS fix property/atom), what it
// communicates and restarts, and its part of the bed step
// (hearth::ParticleStep, physics/hearth_bed_step.h).  Two models:
//   heat_radial_shells.h    radial shells (the default)
//   heat_oriented_cells.h   orientation-resolved cells (keyword cells)
// Everything that depends on which model a fix holds is in these classes.
#ifndef LMP_HEAT_PARTICLE_MODEL_H
#define LMP_HEAT_PARTICLE_MODEL_H

#include <memory>
#include <string>
#include <vector>

#include "hearth_bed_step.h"
#include "hearth_record.h"
#include "pointers.h"

namespace LAMMPS_NS {

class FixHeatShells;

// The keywords that choose and shape the model.
struct ParticleModelOptions {
  int ncells;       // cells per shell (keyword cells; 0: the radial model)
  int cell_shells;  // outer shells with cells (keyword cell_shells)
  int cell_every;   // thermal updates per conduction step inside (0: the default)
};

class HeatParticleModel : protected Pointers {
 public:
  // The model the options choose, for `fix` with thermal model `model`.
  static HeatParticleModel *create(FixHeatShells *fix, const hearth::ThermalModel &model,
                                   const ParticleModelOptions &o);
  virtual ~HeatParticleModel() {}

  // per-atom storage: the shells (ID_shells) first, then the model's own
  void create_shells(const char *t0);
  virtual void create_storage(const char *t0) {}
  virtual void update_pointers();
  // FixConst mask bits the model needs besides END_OF_STEP
  virtual int mask() const { return 0; }
  // at setup: the time step and thermal interval are known
  virtual void setup(int nevery, double timestep, long long last_update_step) {}
  // every step (mask FINAL_INTEGRATE)
  virtual void final_integrate() {}
  // before an update's ghost communication; turns: the atoms' rotations (tag,
  // then 3) appended for the recording, or NULL
  virtual void before_update(std::vector<double> *turns) {}

  // forward communication (values per atom) of what pairs read of a partner
  virtual int comm_values() const { return 1; }
  virtual void pack_comm(int n, const int *list, double *buf) const;
  virtual void unpack_comm(int n, int first, const double *buf);

  // node temperatures per atom besides the shells (0: none), and atom i's
  virtual int nodes() const { return 0; }
  virtual const double *node_temperatures(int i) const { return NULL; }
  virtual void set_node_temperatures(int i, const double *T) {}
  // atom i as the bed step sees it (row: its flow columns)
  virtual hearth::BedParticle particle(int i, double *row) const;
  hearth::ParticleStep &step() { return *step_; }
  double **shell_array() const { return shells_; }
  double surface_temperature(int i) const { return shells_[i][nshells_ - 1]; }
  double mean_temperature(int i) const;
  // every shell and node of atom i at T (a joining particle)
  virtual void set_temperature(int i, double T);
  // atom i's whole thermal state: the shells (core first), then the nodes
  // (state_size() values; a particle carried between floors)
  int state_size() const { return nshells_ + nodes(); }
  void thermal_state(int i, double *out) const;
  void set_thermal_state(int i, const double *in);
  double heat_content(int i, double T_ref) { return step_->heat_content(particle(i, NULL), T_ref); }

  // restart: a tag (the shell count, negative with cells), then the
  // model's own values; decode_restart reads any model's
  virtual int restart_tag() const { return nshells_; }
  virtual void write_restart(std::vector<double> &list) const {}
  virtual void read_restart(const double *values) {}
  // cells per shell and outer shells with cells (0, 0: the radial model)
  virtual void cell_dims(int &ncells, int &cell_shells) const { ncells = cell_shells = 0; }
  // from a restart's tag and the values after its step: the shells, cells,
  // cell shells and how many values the model wrote
  static void decode_restart(int tag, const double *values, int &nshells, int &ncells,
                             int &cell_shells, int &nvalues);

  // the recording (keyword record)
  virtual void describe(hearth::ContactsHeader &h) const {}
  virtual bool records_directions() const { return false; }
  // values per atom of a state row after the shells, and them
  virtual int state_values() const { return 0; }
  virtual void state_row(int i, std::vector<double> &out) const {}
  virtual void state_info(hearth::ShellState &st) const {}
  virtual void state_from_row(const double *row, hearth::ShellState &st) const {}

 protected:
  HeatParticleModel(FixHeatShells *fix, const hearth::ThermalModel &model,
                    hearth::ParticleStep *step);
  FixHeatShells *fix_;
  const hearth::ThermalModel &model_;
  const int nshells_;
  std::unique_ptr<hearth::ParticleStep> step_;
  class FixPropertyAtom *fix_shells_;
  double **shells_;
};

}  // namespace LAMMPS_NS

#endif
