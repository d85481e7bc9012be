#include "fix_heat_shells.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_contact_history_mesh.h"
#include "fix_mesh_surface.h"
#include "fix_property_atom.h"
#include "fix_property_global.h"
#include "fix_wall_gran.h"
#include "force.h"
#include "group.h"
#include "hearth_heat_kernels.h"
#include "modify.h"
#include "neigh_list.h"
#include "pair.h"
#include "tri_mesh.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {

// Default thermal sub-cycling interval in mechanical steps (see README.md,
// "every": chosen from the measurement recorded there).
const int kDefaultEvery = 100;
const int kDefaultShells = 10;  // conventions.md 3: 10 shells of 1 mm

bool is_word(const char *a, const char *b) { return std::strcmp(a, b) == 0; }

}  // namespace

/* ---------------------------------------------------------------------- */

FixHeatShells::FixHeatShells(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg),
      nshells_(kDefaultShells),
      T0_(-1.0),
      lambda_gas_(-1.0),
      alpha_A_(0.0),
      T_ambient_(0.0),
      conductance_(TOTAL),
      particle_particle_(true),
      export_temp_(true),
      last_update_step_(-1),
      ledger_dirty_(true),
      fix_shells_(NULL),
      fix_flows_(NULL),
      fix_temp_(NULL),
      shells_(NULL),
      flows_(NULL),
      temp_(NULL),
      nflow_cols_(0) {
  for (int k = 0; k < L_COUNT; k++) ledger_[k] = 0.0;
  nevery = kDefaultEvery;
  parse_arguments(narg, arg);

  if (!atom->radius_flag || !atom->rmass_flag)
    error->fix_error(FLERR, this,
                     "needs per-atom radius and mass: use atom_style granular (sphere)");

  collect_walls(false);
  ledger_wall_.assign(walls_.size(), 0.0);

  shells_id_ = std::string(id) + "_shells";
  flows_id_ = std::string(id) + "_flows";
  nflow_cols_ = 2 * static_cast<int>(walls_.size()) + 5;

  restart_global = 1;
  scalar_flag = 1;
  extscalar = 0;
  vector_flag = 1;
  size_vector = static_cast<int>(walls_.size()) + 7;
  extvector = 1;
  global_freq = 1;
  comm_forward = 1;
}

FixHeatShells::~FixHeatShells() {}

/* ---------------------------------------------------------------------- */

void FixHeatShells::value_error(const char *keyword, const char *range,
                                const char *given) const {
  char msg[512];
  std::snprintf(msg, sizeof(msg), "keyword '%s' must be %s, got '%s'", keyword,
                range, given);
  error->fix_error(FLERR, const_cast<FixHeatShells *>(this), msg);
}

void FixHeatShells::parse_arguments(int narg, char **arg) {
  int iarg = 3;
  while (iarg < narg) {
    const char *key = arg[iarg];
    int nvalues = 1;
    if (is_word(key, "heat_loss")) nvalues = 2;
    if (iarg + nvalues >= narg) {
      char msg[256];
      std::snprintf(msg, sizeof(msg), "keyword '%s' needs %d value(s)", key, nvalues);
      error->fix_error(FLERR, this, msg);
    }
    const char *v = arg[iarg + 1];
    if (is_word(key, "initial_temperature")) {
      T0_ = force->numeric(FLERR, v);
      if (!(T0_ > 0.0)) value_error(key, "a temperature > 0 K", v);
    } else if (is_word(key, "gas_conductivity")) {
      lambda_gas_ = force->numeric(FLERR, v);
      if (!(lambda_gas_ >= 0.0)) value_error(key, "a conductivity >= 0 W/(m K)", v);
    } else if (is_word(key, "shells")) {
      nshells_ = force->inumeric(FLERR, v);
      if (nshells_ < 1 || nshells_ > 1000)
        value_error(key, "an integer number of shells in [1, 1000]", v);
    } else if (is_word(key, "every")) {
      nevery = force->inumeric(FLERR, v);
      if (nevery < 1) value_error(key, "an integer interval >= 1 time step", v);
    } else if (is_word(key, "heat_loss")) {
      alpha_A_ = force->numeric(FLERR, v);
      if (!(alpha_A_ >= 0.0))
        value_error(key, "a bed-wide alpha*A >= 0 W/K (first value)", v);
      T_ambient_ = force->numeric(FLERR, arg[iarg + 2]);
      if (!(T_ambient_ > 0.0))
        value_error(key, "an ambient temperature > 0 K (second value)", arg[iarg + 2]);
    } else if (is_word(key, "conductance")) {
      if (is_word(v, "total")) conductance_ = TOTAL;
      else if (is_word(v, "solid")) conductance_ = SOLID_ONLY;
      else if (is_word(v, "gas")) conductance_ = GAS_ONLY;
      else value_error(key, "one of total (H_c+H_g), solid (H_c), gas (H_g)", v);
    } else if (is_word(key, "particle_particle")) {
      if (is_word(v, "on")) particle_particle_ = true;
      else if (is_word(v, "off")) particle_particle_ = false;
      else value_error(key, "on or off", v);
    } else if (is_word(key, "export_temp")) {
      if (is_word(v, "yes")) export_temp_ = true;
      else if (is_word(v, "no")) export_temp_ = false;
      else value_error(key, "yes or no", v);
    } else {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "unknown keyword '%s' (accepted: initial_temperature, "
                    "gas_conductivity, shells, every, heat_loss, conductance, "
                    "particle_particle, export_temp)",
                    key);
      error->fix_error(FLERR, this, msg);
    }
    iarg += 1 + nvalues;
  }
  if (T0_ < 0.0)
    error->fix_error(FLERR, this,
                     "keyword 'initial_temperature' (K) is required");
  if (lambda_gas_ < 0.0)
    error->fix_error(FLERR, this, "keyword 'gas_conductivity' (W/(m K)) is required");
}

/* ---------------------------------------------------------------------- */

// Adds an internal fix property/atom NAME (its ID too): a scalar, or a vector
// with one value per entry of `defaults`; `restart` and `ghost` are its
// restart and forward-communication flags.
FixPropertyAtom *FixHeatShells::add_property_atom(const std::string &name, bool vector,
                                                  const std::vector<std::string> &defaults,
                                                  bool restart, bool ghost) {
  std::vector<std::string> a;
  a.push_back(name);
  a.push_back("all");
  a.push_back("property/atom");
  a.push_back(name);
  a.push_back(!vector ? "scalar" : defaults.size() == 1 ? "vector_one_entry" : "vector");
  a.push_back(restart ? "yes" : "no");
  a.push_back(ghost ? "yes" : "no");
  a.push_back("no");
  a.insert(a.end(), defaults.begin(), defaults.end());
  std::vector<char *> argv;
  for (size_t k = 0; k < a.size(); k++) argv.push_back(const_cast<char *>(a[k].c_str()));
  return modify->add_fix_property_atom(static_cast<int>(argv.size()), argv.data(), style);
}

void FixHeatShells::post_create() {
  char t0[64];
  std::snprintf(t0, sizeof(t0), "%.17g", T0_);
  // Shell temperatures, inner (column 1) to surface (column N): restartable.
  fix_shells_ = add_property_atom(shells_id_, true, std::vector<std::string>(nshells_, t0), true, false);
  // Heat flows of the last thermal update: not restarted, not communicated.
  fix_flows_ = add_property_atom(flows_id_, true, std::vector<std::string>(nflow_cols_, "0"), false,
                                 false);
  // A mesh with a temperature switches on fix wall/gran's own (overlap-area)
  // wall heat flux, which then requires the per-atom properties Temp and
  // heatFlux.  Nothing integrates that heatFlux; this fix computes the wall
  // heat itself.  Temp carries the exporting instance's surface temperature.
  fix_temp_ = static_cast<FixPropertyAtom *>(
      modify->find_fix_property("Temp", "property/atom", "scalar", 0, 0, style, false));
  if (!fix_temp_) fix_temp_ = add_property_atom("Temp", false, std::vector<std::string>(1, t0), true, true);
  if (!modify->find_fix_property("heatFlux", "property/atom", "scalar", 0, 0, style, false))
    add_property_atom("heatFlux", false, std::vector<std::string>(1, "0"), false, false);
}

int FixHeatShells::setmask() { return END_OF_STEP; }

/* ---------------------------------------------------------------------- */

// Every mesh of every fix wall/gran is one heat partner with its own
// temperature; the list is fixed when this fix is created (the global vector
// has one entry per wall) and checked again at init.
void FixHeatShells::collect_walls(bool at_init) {
  std::vector<Wall> found;
  bool primitive_seen = false;
  for (int ifix = 0; ifix < modify->nfix; ifix++) {
    Fix *f = modify->fix[ifix];
    if (std::strncmp(f->style, "wall/gran", 9) != 0) continue;
    FixWallGran *wall = static_cast<FixWallGran *>(f);
    if (!wall->is_mesh_wall()) {
      primitive_seen = true;
      continue;
    }
    for (int m = 0; m < wall->n_meshes(); m++) {
      FixMeshSurface *mesh = wall->mesh_list()[m];
      bool dup = false;
      for (size_t w = 0; w < found.size(); w++) dup = dup || found[w].mesh == mesh;
      if (dup) continue;
      Wall w;
      w.mesh_id = mesh->id;
      w.mesh = mesh;
      w.type = mesh->atomTypeWall();
      w.has_temperature = false;
      w.temperature = 0.0;
      found.push_back(w);
    }
  }
  if (!at_init) {
    walls_ = found;
    return;
  }
  if (primitive_seen && comm->me == 0)
    error->warning(FLERR, "fix heat/shells: primitive walls exchange no heat; "
                          "use mesh walls (fix mesh/surface) for heated parts");
  bool same = found.size() == walls_.size();
  for (size_t w = 0; same && w < found.size(); w++) same = found[w].mesh_id == walls_[w].mesh_id;
  if (!same) {
    std::string before, now;
    for (size_t w = 0; w < walls_.size(); w++) before += " " + walls_[w].mesh_id;
    for (size_t w = 0; w < found.size(); w++) now += " " + found[w].mesh_id;
    char msg[1024];
    std::snprintf(msg, sizeof(msg),
                  "the mesh walls changed since this fix was defined (then:%s; "
                  "now:%s); define every fix wall/gran before fix heat/shells",
                  before.empty() ? " none" : before.c_str(),
                  now.empty() ? " none" : now.c_str());
    error->fix_error(FLERR, this, msg);
  }
  for (size_t w = 0; w < found.size(); w++) {
    Wall &wall = walls_[w];
    wall.mesh = found[w].mesh;
    wall.type = found[w].type;
    ScalarContainer<double> *temp =
        wall.mesh->triMesh()->prop().getGlobalProperty<ScalarContainer<double> >("Temp");
    wall.has_temperature = temp != NULL;
    wall.temperature = temp ? (*temp)(0) : 0.0;
    if (!temp && comm->me == 0) {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "fix heat/shells: mesh '%s' has no temperature (fix mesh/surface "
                    "... temperature T); it is treated as adiabatic",
                    wall.mesh_id.c_str());
      error->warning(FLERR, msg);
    }
    if (!wall.mesh->contactHistory()) {
      char msg[512];
      std::snprintf(msg, sizeof(msg), "mesh '%s' keeps no contact history",
                    wall.mesh_id.c_str());
      error->fix_error(FLERR, this, msg);
    }
  }
}

// Material data come from LIGGGHTS' own global properties, so a deck states
// every number once (the same youngsModulus feeds the mechanics).
void FixHeatShells::lookup_materials() {
  const int ntypes = atom->ntypes;
  const char *names[4] = {"thermalConductivity", "thermalCapacity", "youngsModulus",
                          "poissonsRatio"};
  std::vector<double> *targets[4] = {&lambda_, &cp_, &E_, &nu_};
  for (int p = 0; p < 4; p++) {
    FixPropertyGlobal *prop = static_cast<FixPropertyGlobal *>(modify->find_fix_property(
        names[p], "property/global", "peratomtype", 0, 0, style, false));
    if (!prop) {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "needs the material property '%s' (fix ID all property/global "
                    "%s peratomtype v1 ... v%d)",
                    names[p], names[p], ntypes);
      error->fix_error(FLERR, this, msg);
    }
    if (prop->size_vector < ntypes) {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "material property '%s' has %d value(s), needs one per atom "
                    "type (%d)",
                    names[p], prop->size_vector, ntypes);
      error->fix_error(FLERR, this, msg);
    }
    targets[p]->assign(ntypes + 1, 0.0);
    for (int t = 1; t <= ntypes; t++) (*targets[p])[t] = prop->compute_vector(t - 1);
  }
  for (int t = 1; t <= ntypes; t++) {
    char msg[512];
    if (!(lambda_[t] >= 0.0)) {
      std::snprintf(msg, sizeof(msg),
                    "thermalConductivity of atom type %d must be >= 0 W/(m K), got %g",
                    t, lambda_[t]);
      error->fix_error(FLERR, this, msg);
    }
    if (!(cp_[t] > 0.0)) {
      std::snprintf(msg, sizeof(msg),
                    "thermalCapacity of atom type %d must be > 0 J/(kg K), got %g", t,
                    cp_[t]);
      error->fix_error(FLERR, this, msg);
    }
    if (!(E_[t] > 0.0)) {
      std::snprintf(msg, sizeof(msg),
                    "youngsModulus of atom type %d must be > 0 Pa, got %g", t, E_[t]);
      error->fix_error(FLERR, this, msg);
    }
    if (!(nu_[t] > -1.0 && nu_[t] < 0.5)) {
      std::snprintf(msg, sizeof(msg),
                    "poissonsRatio of atom type %d must be in (-1, 0.5), got %g", t,
                    nu_[t]);
      error->fix_error(FLERR, this, msg);
    }
  }
  // k_n per type pair: F_n = k_n * delta is the elastic normal force
  // (conventions.md 3), as in pair_style gran model hooke/stiffness.
  FixPropertyGlobal *kn = static_cast<FixPropertyGlobal *>(modify->find_fix_property(
      "kn", "property/global", "peratomtypepair", 0, 0, style, false));
  if (!kn)
    error->fix_error(FLERR, this,
                     "needs the normal stiffness 'kn' (fix ID all property/global kn "
                     "peratomtypepair ...), as used by pair_style gran model "
                     "hooke/stiffness: F_n = kn * overlap");
  if (kn->size_array_rows < ntypes || kn->size_array_cols < ntypes) {
    char msg[256];
    std::snprintf(msg, sizeof(msg), "property 'kn' is %d x %d, needs %d x %d",
                  kn->size_array_rows, kn->size_array_cols, ntypes, ntypes);
    error->fix_error(FLERR, this, msg);
  }
  kn_.assign(ntypes + 1, std::vector<double>(ntypes + 1, 0.0));
  for (int a = 1; a <= ntypes; a++)
    for (int b = 1; b <= ntypes; b++) kn_[a][b] = kn->compute_array(a - 1, b - 1);
}

/* ---------------------------------------------------------------------- */

void FixHeatShells::init() {
  lookup_materials();
  collect_walls(true);
  if (particle_particle_) {
    if (!force->pair_match("gran", 0))
      error->fix_error(FLERR, this,
                       "particle_particle on needs a granular pair style "
                       "(pair_style gran ...), or set particle_particle off");
    if (force->newton_pair)
      error->fix_error(FLERR, this, "needs newton off (granular pair styles use it)");
  }
  // Only one instance may write the shared per-atom property Temp.
  if (export_temp_) {
    for (int ifix = 0; ifix < modify->nfix; ifix++) {
      Fix *f = modify->fix[ifix];
      if (f == this || !is_word(f->style, style)) continue;
      if (static_cast<FixHeatShells *>(f)->export_temp_) {
        char msg[512];
        std::snprintf(msg, sizeof(msg),
                      "fix '%s' exports Temp as well; give 'export_temp no' to all "
                      "but one fix heat/shells",
                      f->id);
        error->fix_error(FLERR, this, msg);
      }
    }
  }
  update_pointers();
}

void FixHeatShells::update_pointers() {
  shells_ = fix_shells_->array_atom;
  flows_ = fix_flows_->array_atom;
  temp_ = export_temp_ ? fix_temp_->vector_atom : NULL;
}

bigint FixHeatShells::group_count() const {
  bigint local = 0;
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) local++;
  bigint total = 0;
  MPI_Allreduce(&local, &total, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  return total;
}

void FixHeatShells::setup(int) {
  update_pointers();
  if (group_count() == 0) {
    char msg[256];
    std::snprintf(msg, sizeof(msg), "group '%s' holds no atoms", group->names[igroup]);
    error->fix_error(FLERR, this, msg);
  }
  if (last_update_step_ < 0 || last_update_step_ > update->ntimestep)
    last_update_step_ = update->ntimestep;
  export_temperature();
}

void FixHeatShells::export_temperature() {
  if (!temp_) return;
  const int n = nshells_;
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) temp_[i] = shells_[i][n - 1];
  fix_temp_->do_forward_comm();
}

void FixHeatShells::end_of_step() {
  const bigint steps = update->ntimestep - last_update_step_;
  if (steps <= 0) return;
  thermal_update(static_cast<double>(steps) * update->dt);
  last_update_step_ = update->ntimestep;
}

/* ---------------------------------------------------------------------- */

// Conductances of particle i's current wall contacts, per wall, split into
// H_c and H_g (switches applied).  Contacts are those LIGGGHTS' wall fix
// resolved this step, after its own edge/corner/coplanar de-duplication.
void FixHeatShells::sample_wall_contacts(int i, double *g_solid, double *g_gas,
                                         int &ncontacts) {
  const int itype = atom->type[i];
  const double r = atom->radius[i];
  double *xi = atom->x[i];
  for (size_t w = 0; w < walls_.size(); w++) {
    g_solid[w] = g_gas[w] = 0.0;
    const Wall &wall = walls_[w];
    FixContactHistoryMesh *hist = wall.mesh->contactHistory();
    TriMesh *mesh = wall.mesh->triMesh();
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
      ncontacts++;
      if (!wall.has_temperature) continue;
      const int wt = wall.type;
      const double F_n = kn_[itype][wt] * (-dist);
      const hearth::ContactConductance h = hearth::contact_conductance(
          F_n, nu_[itype], hearth::effective_radius_wall(r),
          hearth::effective_modulus(E_[itype], E_[wt]),
          hearth::harmonic_conductivity(lambda_[itype], lambda_[wt]), lambda_gas_);
      if (conductance_ != GAS_ONLY) g_solid[w] += h.solid;
      if (conductance_ != SOLID_ONLY) g_gas[w] += h.gas;
    }
  }
}

void FixHeatShells::thermal_update(double dt) {
  update_pointers();
  const int nlocal = atom->nlocal;
  const int n = nshells_;
  const int nwall = static_cast<int>(walls_.size());
  const int *mask = atom->mask;
  const int *type = atom->type;
  const double *radius = atom->radius;
  const double *rmass = atom->rmass;

  comm->forward_comm_fix(this);  // surface temperatures of ghost atoms

  q_pp_solid_.assign(nlocal, 0.0);
  q_pp_gas_.assign(nlocal, 0.0);
  n_pp_.assign(nlocal, 0);

  // Particle-particle exchange, explicit in both temperatures so that the
  // pair flux is antisymmetric and an isolated group conserves energy.
  if (particle_particle_) {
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
        const double overlap = radsum - std::sqrt(rsq);
        const int ti = type[i], tj = type[j];
        // eq. 5 uses the particle's Poisson ratio; for two particle types the
        // mean of the two (1 - nu^2) factors.
        const double one_minus_nu2 =
            0.5 * ((1.0 - nu_[ti] * nu_[ti]) + (1.0 - nu_[tj] * nu_[tj]));
        const hearth::ContactConductance h = hearth::contact_conductance(
            kn_[ti][tj] * overlap, std::sqrt(1.0 - one_minus_nu2),
            hearth::effective_radius(radius[i], radius[j]),
            hearth::effective_modulus(E_[ti], E_[tj]),
            hearth::harmonic_conductivity(lambda_[ti], lambda_[tj]), lambda_gas_);
        const double hs = conductance_ != GAS_ONLY ? h.solid : 0.0;
        const double hg = conductance_ != SOLID_ONLY ? h.gas : 0.0;
        const double dT = shells_[j][n - 1] - shells_[i][n - 1];
        q_pp_solid_[i] += hs * dT;
        q_pp_gas_[i] += hg * dT;
        n_pp_[i]++;
        double gross = 0.5 * std::fabs((hs + hg) * dT) * dt;
        if (j < nlocal) {
          q_pp_solid_[j] -= hs * dT;
          q_pp_gas_[j] -= hg * dT;
          n_pp_[j]++;
          gross *= 2.0;
        }
        ledger_[L_PP_GROSS] += gross;
      }
    }
  }

  const double g_loss = alpha_A_ > 0.0 ? hearth::heat_loss_conductance(
                                             alpha_A_, static_cast<long>(group_count()))
                                       : 0.0;
  wall_g_.assign(2 * nwall, 0.0);
  shell_C_.resize(n);
  shell_G_.resize(n > 1 ? n - 1 : 1);
  shell_work_.resize(2 * n);
  double *g_solid = wall_g_.data(), *g_gas = wall_g_.data() + nwall;

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const int ti = type[i];
    int nwc = 0;
    sample_wall_contacts(i, g_solid, g_gas, nwc);

    double G_ext = g_loss, S = g_loss * T_ambient_;
    for (int w = 0; w < nwall; w++) {
      const double g = g_solid[w] + g_gas[w];
      G_ext += g;
      S += g * walls_[w].temperature;
    }
    const double Q_expl = q_pp_solid_[i] + q_pp_gas_[i];

    const double C_total = rmass[i] * cp_[ti];
    for (int k = 0; k < n; k++) shell_C_[k] = C_total * hearth::shell_volume_fraction(k, n);
    for (int k = 0; k < n - 1; k++)
      shell_G_[k] = hearth::shell_conductance(k, n, radius[i], lambda_[ti]);

    double *T = shells_[i];
    double E_old = 0.0;
    for (int k = 0; k < n; k++) E_old += shell_C_[k] * T[k];
    hearth::shell_implicit_step(n, dt, shell_C_.data(), shell_G_.data(), G_ext, S, Q_expl,
                                T, shell_work_.data());
    double E_new = 0.0;
    for (int k = 0; k < n; k++) E_new += shell_C_[k] * T[k];

    // Heat actually delivered over the step, with the new surface temperature
    // (the implicit boundary terms): the ledger closes to round-off.
    const double Ts = T[n - 1];
    double *row = flows_[i];
    for (int w = 0; w < nwall; w++) {
      const double dTw = walls_[w].temperature - Ts;
      const double qs = g_solid[w] * dTw, qg = g_gas[w] * dTw;
      row[2 * w] = qs;
      row[2 * w + 1] = qg;
      ledger_wall_[w] += (qs + qg) * dt;
      ledger_[L_WALL_SOLID] += qs * dt;
      ledger_[L_WALL_GAS] += qg * dt;
    }
    const double q_loss = g_loss * (Ts - T_ambient_);
    row[2 * nwall] = q_pp_solid_[i];
    row[2 * nwall + 1] = q_pp_gas_[i];
    row[2 * nwall + 2] = q_loss;
    row[2 * nwall + 3] = nwc;
    row[2 * nwall + 4] = n_pp_[i];
    ledger_[L_LOSS] += q_loss * dt;
    ledger_[L_PP_NET] += Q_expl * dt;
    ledger_[L_STORED] += E_new - E_old;
  }
  ledger_dirty_ = true;
  export_temperature();
}

/* ---------------------------------------------------------------------- */

double FixHeatShells::compute_scalar() {
  update_pointers();  // per-atom arrays move when atoms migrate or grow
  double local[2] = {0.0, 0.0}, total[2];
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) {
      local[0] += shells_[i][nshells_ - 1];
      local[1] += 1.0;
    }
  MPI_Allreduce(local, total, 2, MPI_DOUBLE, MPI_SUM, world);
  return total[1] > 0 ? total[0] / total[1] : 0.0;
}

// Global ledger totals: walls 0..M-1, then the LedgerSlot entries.  Reduced
// once per thermal update (all ranks call the outputs collectively), not once
// per vector element.
const std::vector<double> &FixHeatShells::ledger_totals() {
  if (!ledger_dirty_) return ledger_total_;
  const int nwall = static_cast<int>(walls_.size());
  std::vector<double> local(ledger_wall_);
  local.insert(local.end(), ledger_, ledger_ + L_COUNT);
  ledger_total_.assign(nwall + L_COUNT, 0.0);
  MPI_Allreduce(local.data(), ledger_total_.data(), nwall + L_COUNT, MPI_DOUBLE, MPI_SUM, world);
  ledger_dirty_ = false;
  return ledger_total_;
}

// 1..M: energy in from wall m [J]; M+1, M+2: all walls through H_c, H_g;
// M+3: energy lost by the loss term; M+4: net from particle-particle
// conduction (~0); M+5: change of stored heat; M+6: closure error
// (M+5) - (sum walls - loss + pp); M+7: gross particle-particle exchange.
double FixHeatShells::compute_vector(int index) {
  const int nwall = static_cast<int>(walls_.size());
  const std::vector<double> &total = ledger_totals();
  if (index < nwall) return total[index];
  const double *L = total.data() + nwall;
  switch (index - nwall) {
    case 0: return L[L_WALL_SOLID];
    case 1: return L[L_WALL_GAS];
    case 2: return L[L_LOSS];
    case 3: return L[L_PP_NET];
    case 4: return L[L_STORED];
    case 5: {
      double walls = 0.0;
      for (int w = 0; w < nwall; w++) walls += total[w];
      return L[L_STORED] - (walls - L[L_LOSS] + L[L_PP_NET]);
    }
    case 6: return L[L_PP_GROSS];
  }
  return 0.0;
}

/* ---------------------------------------------------------------------- */

void FixHeatShells::write_restart(FILE *fp) {
  const std::vector<double> &total = ledger_totals();
  if (comm->me != 0) return;
  std::vector<double> list;
  list.push_back(static_cast<double>(walls_.size()));
  list.push_back(nshells_);
  list.push_back(static_cast<double>(last_update_step_));
  list.insert(list.end(), total.begin(), total.end());
  const int size = static_cast<int>(list.size() * sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list.data(), sizeof(double), list.size(), fp);
}

void FixHeatShells::restart(char *buf) {
  const double *list = reinterpret_cast<double *>(buf);
  const int nwall = static_cast<int>(list[0]);
  const int nsh = static_cast<int>(list[1]);
  if (nwall != static_cast<int>(walls_.size()) || nsh != nshells_) {
    char msg[256];
    std::snprintf(msg, sizeof(msg),
                  "restart file has %d wall(s) and %d shell(s), this fix %d and %d",
                  nwall, nsh, static_cast<int>(walls_.size()), nshells_);
    error->fix_error(FLERR, this, msg);
  }
  last_update_step_ = static_cast<bigint>(list[2]);
  // The global totals live on rank 0; other ranks start their share at 0.
  const bool mine = comm->me == 0;
  for (int w = 0; w < nwall; w++) ledger_wall_[w] = mine ? list[3 + w] : 0.0;
  for (int k = 0; k < L_COUNT; k++) ledger_[k] = mine ? list[3 + nwall + k] : 0.0;
  ledger_dirty_ = true;
}

int FixHeatShells::pack_comm(int n, int *list, double *buf, int, int *) {
  for (int i = 0; i < n; i++) buf[i] = shells_[list[i]][nshells_ - 1];
  return 1;  // LIGGGHTS 3.8: values per atom, not the buffer length
}

void FixHeatShells::unpack_comm(int n, int first, double *buf) {
  for (int i = 0; i < n; i++) shells_[first + i][nshells_ - 1] = buf[i];
}
