// fix ID group heat/shells keyword value ...
//
// Vargas-McCarthy contact heat transfer (solid contact + gas layer) between
// particles and between particles and mesh walls, radially resolved particles
// (implicit shells) and a bed-wide heat-loss term: section 2.2 and eq. 12 of
// Hilse et al. (2023).  Syntax and equations: liggghts_plugin/README.md.
// The physics lives in hearth_heat_kernels.h; this class parses, looks up
// materials and contacts, loops and communicates.
#ifndef LMP_FIX_HEAT_SHELLS_H
#define LMP_FIX_HEAT_SHELLS_H

#include <string>
#include <vector>

#include "fix.h"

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
  double compute_scalar();
  double compute_vector(int);
  void write_restart(FILE *);
  void restart(char *);
  int pack_comm(int, int *, double *, int, int *);
  void unpack_comm(int, int, double *);

  // Which parts of H = H_c + H_g (eq. 3) transfer heat.
  enum Conductance { TOTAL, SOLID_ONLY, GAS_ONLY };

 private:
  struct Wall {
    std::string mesh_id;           // fix mesh/surface ID
    class FixMeshSurface *mesh;
    int type;                      // wall material (atom type)
    bool has_temperature;
    double temperature;            // [K]
  };

  // Cumulative energy ledger [J], local to this process (summed on output).
  enum LedgerSlot { L_WALL_SOLID, L_WALL_GAS, L_LOSS, L_PP_NET, L_STORED, L_PP_GROSS,
                    L_COUNT };

  void parse_arguments(int narg, char **arg);
  void collect_walls(bool at_init);
  void lookup_materials();
  class FixPropertyAtom *add_property_atom(const std::string &name, bool vector,
                                           const std::vector<std::string> &defaults,
                                           bool restart, bool ghost);
  const std::vector<double> &ledger_totals();
  void update_pointers();
  void thermal_update(double dt);
  void sample_wall_contacts(int i, double *g_solid, double *g_gas, int &ncontacts);
  void export_temperature();
  bigint group_count() const;
  void value_error(const char *keyword, const char *range, const char *given) const;

  // parameters
  int nshells_;
  double T0_;                 // initial temperature [K]
  double lambda_gas_;         // [W/(m K)]
  double alpha_A_;            // bed-wide heat-loss parameter [W/K]
  double T_ambient_;          // [K]
  Conductance conductance_;
  bool particle_particle_;
  bool export_temp_;

  // state
  std::vector<Wall> walls_;
  bigint last_update_step_;
  std::vector<double> ledger_wall_;   // per wall, cumulative [J]
  double ledger_[L_COUNT];
  bool ledger_dirty_;                 // local sums changed since ledger_total_
  std::vector<double> ledger_total_;  // global sums (ledger_totals)

  // properties (per atom type) and stiffness (per type pair)
  std::vector<double> lambda_, cp_, E_, nu_;
  std::vector<std::vector<double> > kn_;

  // per-atom storage, owned by internal fix property/atom instances
  class FixPropertyAtom *fix_shells_, *fix_flows_, *fix_temp_;
  double **shells_, **flows_;
  double *temp_;
  std::string shells_id_, flows_id_;
  int nflow_cols_;

  // scratch
  std::vector<double> q_pp_solid_, q_pp_gas_, wall_g_, shell_work_, shell_C_, shell_G_;
  std::vector<int> n_pp_;
};

}  // namespace LAMMPS_NS

#endif
