// fix ID group heat/shells keyword value ...
//
// Vargas-McCarthy contact heat transfer (solid contact + gas layer) between
// particles and between particles and mesh walls, radially resolved particles
// (implicit shells) and a bed-wide heat-loss term: section 2.2 and eq. 12 of
// Hilse et al. (2023).  Syntax and equations: liggghts_plugin/README.md.
// The physics lives in liggghts_plugin/physics/ (no LIGGGHTS types there);
// this class parses, looks up materials and contacts, loops and communicates:
//   fix_heat_shells.cpp         parsing, setup, restart, communication
//   fix_heat_shells_update.cpp  one thermal update, the global outputs
//   fix_heat_shells_record.cpp  the replay recording (keyword record)
//   fix_heat_shells_cells.cpp   orientation-resolved particles (keyword cells)
//   fix_heat_shells_feed.cpp    particles that join and leave (charge, discharge)
#ifndef LMP_FIX_HEAT_SHELLS_H
#define LMP_FIX_HEAT_SHELLS_H

#include <memory>
#include <string>
#include <vector>

#include "fix.h"
#include "fix_heat_walls.h"
#include "hearth_record.h"
#include "hearth_oriented_update.h"
#include "hearth_sphere_cells.h"
#include "hearth_thermal_step.h"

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

  // Which parts of H = H_c + H_g (eq. 3) transfer heat.
  enum Conductance { TOTAL, SOLID_ONLY, GAS_ONLY };

  // The group's turnover so far (global; collective): particles charged
  // (joined after the start), gone (left the group: discharged or lost) and
  // written to the discharge log (fell below its height).
  struct Turnover {
    double charged, gone, discharged;
  };
  Turnover turnover();

 private:
  // A heat partner: a mesh wall, or a primitive wall (or one height zone of
  // it); its thermal data are model_.walls[same index].
  struct Wall {
    std::string name;                 // mesh ID, or wall fix ID (+ " zone k")
    class FixMeshSurface *mesh;       // a mesh wall, else NULL
    class FixWallGran *primitive;     // a primitive wall's fix, else NULL
    double z_low, z_high;             // contact-point heights of this zone [m]
    int zone;                         // zone index of a primitive (0: the first or only)
  };
  void parse_arguments(int narg, char **arg);
  void collect_walls(bool at_init);
  void check_wall_keywords(const std::vector<Wall> &found) const;
  void warn_adiabatic(const char *kind, const std::string &name, const char *how) const;
  double wall_radius(const Wall &w);
  void sample_primitive_contact(int i, int first_wall, double *g_solid, double *g_gas,
                                int &ncontacts);
  void add_wall_contact(int i, int w, double delta, const double *to_contact, double *g_solid,
                        double *g_gas, int &ncontacts);
  void lookup_materials();
  class FixPropertyAtom *add_property_atom(const std::string &name, bool vector,
                                           const std::vector<std::string> &defaults,
                                           bool restart, bool ghost);
  const std::vector<double> &ledger_totals();
  void update_pointers();
  void thermal_update(double dt);
  void radial_thermal_update(double dt);
  void sample_wall_contacts(int i, double *g_solid, double *g_gas, int &ncontacts);
  void record_update();
  void gather_frame(hearth::ContactFrame &frame, bool positions);
  static void push_direction(std::vector<float> &out, const double *v, double sign);
  void count_exposed(bool exposure, long &n_particles, long &n_exposed) const;
  hearth::ShellState gather_state();
  void record_error(const std::string &what) const;
  void export_temperature();
  // orientation-resolved particles (fix_heat_shells_cells.cpp)
  void cells_post_create(const char *t0);
  void apply_rotations();
  int contact_cell(int i, const double *to_contact_space) const;
  void cells_thermal_update(double dt);
  void cells_properties(int i);
  int cells_pack_comm(int n, int *list, double *buf) const;
  int surface_offset() const;   // index of the first surface cell in ID_cells
  int cell_nodes() const;       // node temperatures per atom in ID_cells (0: no cells)
  void cells_unpack_comm(int n, int first, const double *buf);
  bigint group_count() const;
  // particles that join and leave (fix_heat_shells_feed.cpp)
  void feed_post_create();
  void feed_setup();
  void feed_before_update();
  void feed_after_update();
  void open_discharge_log();
  double heat_content(int i);
  void value_error(const char *keyword, const char *range, const char *given) const;

  // parameters
  // model_ holds shells, gas conductivity, loss, switches, materials (per
  // atom type, looked up at init), stiffness and the walls' thermal data.
  hearth::ThermalModel model_;
  double T0_;                 // initial temperature [K]
  Conductance conductance_;
  bool export_temp_;

  // steady-state replay recording (keyword record): window of steps
  // (record_start_, record_end_], positions every record_positions_ steps
  std::string record_prefix_;
  bigint record_start_, record_end_, record_positions_;
  std::unique_ptr<hearth::BinaryFile> record_file_;  // rank 0 while recording
  std::vector<hearth::WallContactEntry> rec_walls_;   // this update, local
  std::vector<hearth::PairContactEntry> rec_pairs_;
  // with cells: the contacts' directions (3 each, in rec_walls_/rec_pairs_
  // order) and each atom's rotation at this update (tag, then 3)
  std::vector<float> rec_wall_u_, rec_pair_u_;
  std::vector<double> rec_turn_;
  bool recording_now_;

  // the walls' thermal data: this fix's wall keywords and every fix heat/walls
  FixHeatWalls::Tables wall_tables_;

  // state
  std::vector<Wall> walls_;
  bigint last_update_step_;
  hearth::EnergyLedger ledger_;       // cumulative [J], local to this process
  double stats_[hearth::CONTACT_STATS];  // contact statistics of the last update, local
  bool ledger_dirty_;                 // local sums changed since ledger_total_
  std::vector<double> ledger_total_;  // global sums (ledger_totals)

  // per-atom storage, owned by internal fix property/atom instances
  class FixPropertyAtom *fix_shells_, *fix_flows_, *fix_temp_;
  double **shells_, **flows_;
  double *temp_;
  std::string shells_id_, flows_id_;
  int nflow_cols_;

  // orientation-resolved particles (keyword cells): ncells_ surface cells per
  // shell (0: the radial model), the temperatures shell-major per atom, the
  // orientation quaternion and the rotation accumulated since the last update
  int ncells_, ncell_shells_;     // cells per shell, outer shells with cells (keyword cell_shells)
  int cell_every_;                // thermal updates per conduction step inside the particles (0: default)
  int cell_every_now_;            // the same, as used (setup)
  bigint last_conduct_step_;      // time step of the last conduction step
  std::unique_ptr<hearth::SphereCells> cells_;
  class FixPropertyAtom *fix_cells_, *fix_orient_;
  double **cellT_, **orient_;
  std::string cells_id_, orient_id_;
  hearth::OrientedProperties oprops_;
  int oprops_type_;
  double oprops_radius_, oprops_mass_;
  std::vector<hearth::CellContact> cell_contacts_;  // of the particle being updated
  std::vector<double> cell_pp_solid_, cell_pp_gas_;  // per local atom and cell [W]
  hearth::CellScratch cell_scratch_;

  // the loss term of this update: per local atom covered (heat_loss_share
  // exposed) and its loss conductance [W/K]
  std::vector<char> covered_;
  std::vector<double> loss_share_;

  // particles that join and leave (keywords feed_temperature, discharge_log):
  // per atom the step it was first seen (-1: not yet), its heat content at the
  // last update relative to T0_ [J] and whether it is in the discharge log
  double T_feed_;                  // [K] of a particle that joins
  std::string discharge_path_;     // empty: no log
  double discharge_z_;             // [m] a particle below it is written to the log
  FILE *discharge_fp_;             // rank 0
  class FixPropertyAtom *fix_feed_;
  double **feed_;
  std::string feed_id_;
  bool started_;                   // the initial bed is known (at the first setup)
  double content_total_;           // the group's heat content after the last update [J]
  double count_total_;             // the group's particles then
  double discharged_;              // particles written to the discharge log

  // scratch
  std::vector<double> wall_g_;
  hearth::PairFlows pair_flows_;
  hearth::ShellScratch scratch_;
};

}  // namespace LAMMPS_NS

#endif
