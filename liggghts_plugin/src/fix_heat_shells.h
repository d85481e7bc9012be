// fix ID group heat/shells keyword value ...
//
// Vargas-McCarthy contact heat transfer (solid contact + gas layer) between
// particles and between particles and walls, resolved particles and a
// bed-wide heat-loss term: section 2.2 and eq. 12 of Hilse et al. (2023).
// Syntax and equations: liggghts_plugin/README.md.  The physics lives in
// liggghts_plugin/physics/ (no LIGGGHTS types there; the bed step,
// hearth_bed_step.h, is shared with hearth-replay).  This class parses,
// finds its walls, lists the contacts, loops and communicates; it owns
//   a particle model   heat_particle_model.h (radial shells or cells)
//   a recorder         heat_recorder.h (keyword record)
//   a feed             heat_feed.h (particles that join and leave)
// Files: fix_heat_shells.cpp (parsing, setup, restart, communication),
// fix_heat_shells_walls.cpp (walls and materials), fix_heat_shells_update.cpp
// (one thermal update, the global outputs).
#ifndef LMP_FIX_HEAT_SHELLS_H
#define LMP_FIX_HEAT_SHELLS_H

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "fix.h"
#include "fix_heat_walls.h"
#include "hearth_bed_step.h"
#include "hearth_thermal_step.h"
#include "heat_feed.h"
#include "heat_particle_model.h"
#include "heat_recorder.h"

namespace LAMMPS_NS {

class FixHeatShells : public Fix {
 public:
  FixHeatShells(class LAMMPS *, int, char **);
  ~FixHeatShells();
  void post_create();
  int setmask();
  void init();
  void setup(int);
  void end_of_step();
  void final_integrate();
  double compute_scalar();
  double compute_vector(int);
  void write_restart(FILE *);
  void restart(char *);
  int pack_comm(int, int *, double *, int, int *);
  void unpack_comm(int, int, double *);

  // The group's turnover so far (global; collective): particles charged
  // (joined after the start), gone (left the group: discharged or lost) and
  // written to the discharge log (fell below its height).
  struct Turnover {
    double charged, gone, discharged;
  };
  Turnover turnover();

  // for the parts this fix owns (model, recorder, feed)
  class LAMMPS *lammps() const {
    return lmp;
  }
  class FixPropertyAtom *add_property_atom(const std::string &name, bool vector,
                                           const std::vector<std::string> &defaults, bool restart,
                                           bool ghost);
  HeatParticleModel &particles() { return *particles_; }
  const HeatParticleModel &particles() const { return *particles_; }
  const hearth::ThermalModel &thermal_model() const { return model_; }
  double **shells() const { return particles_->shell_array(); }
  int nwalls() const { return static_cast<int>(walls_.size()); }
  const std::vector<char> &covered() const { return covered_; }
  const HeatFeed &feed() const { return *feed_; }
  bigint group_count() const;  // the group's particles (collective)
  const std::vector<double> &ledger_totals();

 private:
  // A heat partner: a mesh wall, or a primitive wall (or one height zone of
  // it); its thermal data are model_.walls[same index].
  struct Wall {
    std::string name;              // mesh ID, or wall fix ID (+ " zone k")
    class FixMeshSurface *mesh;    // a mesh wall, else NULL
    class FixWallGran *primitive;  // a primitive wall's fix, else NULL
    double z_low, z_high;          // contact-point heights of this zone [m]
    int zone;                      // zone index of a primitive (0: the first or only)
    // a mesh's facet groups (wall_facets): per facet index the group of
    // ThermalModel::facets, 0 none (empty: the mesh has no groups)
    std::vector<uint8_t> facet_group;
  };
  // parsing (fix_heat_shells.cpp)
  void parse_arguments(int narg, char **arg);
  int keyword_values(const char *key) const;
  bool parse_thermal(const char *key, char **v);
  bool parse_model(const char *key, char **v);
  bool parse_output(const char *key, char **v);
  void check_arguments();
  void unknown_keyword(const char *key) const;
  void value_error(const char *keyword, const char *range, const char *given) const;
  // walls and materials (fix_heat_shells_walls.cpp)
  void collect_walls(bool at_init);
  void find_walls(std::vector<Wall> &found) const;
  void wall_thermal_data();
  void check_wall_keywords(const std::vector<Wall> &found) const;
  void check_adiabatic(const char *kind, const std::string &id, bool heated, const char *how) const;
  double wall_radius(const Wall &w);
  void lookup_materials();
  void check_concave_walls();
  void sample_wall_contacts(int i);
  void sample_primitive_contact(int i, int first_wall);
  void add_wall_contact(int i, int w, double dist, const double *to_contact, int group = 0);
  void wall_facet_groups();
  void wall_facet_lookup();
  // one thermal update (fix_heat_shells_update.cpp)
  void update_pointers();
  void thermal_update(double dt);
  void list_pairs();
  void loss_shares();
  void count_exposed(bool exposure, long &n_particles, long &n_exposed) const;
  void export_temperature();

  // parameters: model_ holds shells, gas conductivity, loss, switches,
  // materials (per atom type, looked up at init), stiffness and the walls'
  // thermal data
  hearth::ThermalModel model_;
  double T0_;  // initial temperature [K]
  // keyword type_temperature: atom types that start elsewhere (type, T [K])
  std::vector<std::pair<int, double>> type_T0_;
  void start_type_temperatures();
  bool export_temp_;
  ParticleModelOptions model_options_;
  RecordOptions record_options_;
  FeedOptions feed_options_;
  // the walls' thermal data: this fix's wall keywords and every fix heat/walls
  FixHeatWalls::Tables wall_tables_;

  // the parts
  std::unique_ptr<HeatParticleModel> particles_;
  std::unique_ptr<HeatRecorder> recorder_;
  std::unique_ptr<HeatFeed> feed_;

  // state
  std::vector<Wall> walls_;
  bigint last_update_step_;
  hearth::EnergyLedger ledger_;          // cumulative [J], local to this process
  double stats_[hearth::CONTACT_STATS];  // contact statistics of the last update, local
  bool ledger_dirty_;                    // local sums changed since ledger_total_
  std::vector<double> ledger_total_;     // global sums (ledger_totals)

  // per-atom storage, owned by internal fix property/atom instances (the
  // model owns the temperatures)
  class FixPropertyAtom *fix_flows_, *fix_temp_, *fix_mean_;
  double **flows_;
  double *temp_, *mean_;  // Temp (when exported) and ID_mean, the volume-mean temperature
  int nflow_cols_;

  // one update: the bed's particles (local, then ghosts), the local group
  // members, their contacts; the loss term per local atom: covered
  // (heat_loss_share exposed) and its loss conductance [W/K]
  std::vector<hearth::BedParticle> bed_;
  std::vector<int> members_;
  hearth::BedContacts contacts_;
  std::vector<char> covered_;
  std::vector<double> loss_share_;
  std::vector<double> wall_g_;
};

}  // namespace LAMMPS_NS

#endif
