#include "fix_heat_shells.h"

#include <algorithm>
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
// Contact statistics of the last update appended to the global vector:
// wall conductance, pair conductance [W/K], wall contacts, pair contacts.
const int kContactStats = 4;

bool is_word(const char *a, const char *b) { return std::strcmp(a, b) == 0; }

// A time-step count given as a number: -1 (rejected by the caller) unless a
// whole number (force->numeric reads doubles; steps < 2^53 are exact).
bigint step_value(double v) {
  return v == std::floor(v) && std::fabs(v) < 9.0e15 ? static_cast<bigint>(v) : -1;
}

}  // namespace

/* ---------------------------------------------------------------------- */

FixHeatShells::FixHeatShells(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg),
      T0_(-1.0),
      conductance_(TOTAL),
      export_temp_(true),
      record_start_(-1),
      record_end_(-1),
      record_positions_(0),
      recording_now_(false),
      last_update_step_(-1),
      ledger_dirty_(true),
      fix_shells_(NULL),
      fix_flows_(NULL),
      fix_temp_(NULL),
      shells_(NULL),
      flows_(NULL),
      temp_(NULL),
      nflow_cols_(0) {
  nevery = kDefaultEvery;
  for (int k = 0; k < kContactStats; k++) stats_[k] = 0.0;
  model_.nshells = kDefaultShells;
  model_.lambda_gas = -1.0;
  parse_arguments(narg, arg);

  if (!atom->radius_flag || !atom->rmass_flag)
    error->fix_error(FLERR, this,
                     "needs per-atom radius and mass: use atom_style granular (sphere)");

  collect_walls(false);
  ledger_ = hearth::EnergyLedger(static_cast<int>(walls_.size()));

  shells_id_ = std::string(id) + "_shells";
  flows_id_ = std::string(id) + "_flows";
  nflow_cols_ = hearth::flow_columns(static_cast<int>(walls_.size()));

  restart_global = 1;
  scalar_flag = 1;
  extscalar = 0;
  vector_flag = 1;
  size_vector = static_cast<int>(walls_.size()) + 7 + kContactStats;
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
    if (is_word(key, "record")) nvalues = 3;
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
      model_.lambda_gas = force->numeric(FLERR, v);
      if (!(model_.lambda_gas >= 0.0)) value_error(key, "a conductivity >= 0 W/(m K)", v);
    } else if (is_word(key, "shells")) {
      model_.nshells = force->inumeric(FLERR, v);
      if (model_.nshells < 1 || model_.nshells > 1000)
        value_error(key, "an integer number of shells in [1, 1000]", v);
    } else if (is_word(key, "every")) {
      nevery = force->inumeric(FLERR, v);
      if (nevery < 1) value_error(key, "an integer interval >= 1 time step", v);
    } else if (is_word(key, "heat_loss")) {
      model_.alpha_A = force->numeric(FLERR, v);
      if (!(model_.alpha_A >= 0.0))
        value_error(key, "a bed-wide alpha*A >= 0 W/K (first value)", v);
      model_.T_ambient = force->numeric(FLERR, arg[iarg + 2]);
      if (!(model_.T_ambient > 0.0))
        value_error(key, "an ambient temperature > 0 K (second value)", arg[iarg + 2]);
    } else if (is_word(key, "conductance")) {
      if (is_word(v, "total")) conductance_ = TOTAL;
      else if (is_word(v, "solid")) conductance_ = SOLID_ONLY;
      else if (is_word(v, "gas")) conductance_ = GAS_ONLY;
      else value_error(key, "one of total (H_c+H_g), solid (H_c), gas (H_g)", v);
      model_.use_solid = conductance_ != GAS_ONLY;
      model_.use_gas = conductance_ != SOLID_ONLY;
    } else if (is_word(key, "particle_particle")) {
      if (is_word(v, "on")) model_.particle_particle = true;
      else if (is_word(v, "off")) model_.particle_particle = false;
      else value_error(key, "on or off", v);
    } else if (is_word(key, "record")) {
      record_prefix_ = v;
      record_start_ = step_value(force->numeric(FLERR, arg[iarg + 2]));
      record_end_ = step_value(force->numeric(FLERR, arg[iarg + 3]));
      if (record_start_ < 0)
        value_error(key, "a window start step >= 0 (second value)", arg[iarg + 2]);
      if (record_end_ <= record_start_)
        value_error(key, "a window end step > the start step (third value)", arg[iarg + 3]);
    } else if (is_word(key, "record_positions")) {
      record_positions_ = step_value(force->numeric(FLERR, v));
      if (record_positions_ < 0)
        value_error(key, "an interval >= 0 time steps (0: no positions)", v);
    } else if (is_word(key, "export_temp")) {
      if (is_word(v, "yes")) export_temp_ = true;
      else if (is_word(v, "no")) export_temp_ = false;
      else value_error(key, "yes or no", v);
    } else {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "unknown keyword '%s' (accepted: initial_temperature, "
                    "gas_conductivity, shells, every, heat_loss, conductance, "
                    "particle_particle, export_temp, record, record_positions)",
                    key);
      error->fix_error(FLERR, this, msg);
    }
    iarg += 1 + nvalues;
  }
  if (T0_ < 0.0)
    error->fix_error(FLERR, this,
                     "keyword 'initial_temperature' (K) is required");
  if (record_start_ >= 0 && (record_start_ % nevery || record_end_ % nevery)) {
    char msg[256];
    std::snprintf(msg, sizeof(msg),
                  "keyword 'record': window steps %ld and %ld must be multiples of "
                  "'every' (%d), so that thermal updates fall on them",
                  static_cast<long>(record_start_), static_cast<long>(record_end_), nevery);
    error->fix_error(FLERR, this, msg);
  }
  if (record_positions_ > 0 && record_positions_ % nevery) {
    char msg[256];
    std::snprintf(msg, sizeof(msg),
                  "keyword 'record_positions' (%ld steps) must be a multiple of 'every' (%d)",
                  static_cast<long>(record_positions_), nevery);
    error->fix_error(FLERR, this, msg);
  }
  if (model_.lambda_gas < 0.0)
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
  fix_shells_ = add_property_atom(shells_id_, true, std::vector<std::string>(model_.nshells, t0), true, false);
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
  model_.walls.resize(found.size());
  for (size_t w = 0; w < found.size(); w++) {
    Wall &wall = walls_[w];
    wall.mesh = found[w].mesh;
    ScalarContainer<double> *temp =
        wall.mesh->triMesh()->prop().getGlobalProperty<ScalarContainer<double> >("Temp");
    hearth::ThermalWall &thermal = model_.walls[w];
    thermal.type = wall.mesh->atomTypeWall();
    thermal.heated = temp != NULL;
    thermal.temperature = temp ? (*temp)(0) : 0.0;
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
  std::vector<double> lambda, cp, E, nu;
  std::vector<double> *targets[4] = {&lambda, &cp, &E, &nu};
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
    if (!(lambda[t] >= 0.0)) {
      std::snprintf(msg, sizeof(msg),
                    "thermalConductivity of atom type %d must be >= 0 W/(m K), got %g",
                    t, lambda[t]);
      error->fix_error(FLERR, this, msg);
    }
    if (!(cp[t] > 0.0)) {
      std::snprintf(msg, sizeof(msg),
                    "thermalCapacity of atom type %d must be > 0 J/(kg K), got %g", t,
                    cp[t]);
      error->fix_error(FLERR, this, msg);
    }
    if (!(E[t] > 0.0)) {
      std::snprintf(msg, sizeof(msg),
                    "youngsModulus of atom type %d must be > 0 Pa, got %g", t, E[t]);
      error->fix_error(FLERR, this, msg);
    }
    if (!(nu[t] > -1.0 && nu[t] < 0.5)) {
      std::snprintf(msg, sizeof(msg),
                    "poissonsRatio of atom type %d must be in (-1, 0.5), got %g", t,
                    nu[t]);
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
  model_.kn.assign(ntypes + 1, std::vector<double>(ntypes + 1, 0.0));
  for (int a = 1; a <= ntypes; a++)
    for (int b = 1; b <= ntypes; b++) model_.kn[a][b] = kn->compute_array(a - 1, b - 1);
  model_.material.assign(ntypes + 1, hearth::Material());
  for (int t = 1; t <= ntypes; t++) {
    hearth::Material m = {lambda[t], cp[t], E[t], nu[t]};
    model_.material[t] = m;
  }
}

/* ---------------------------------------------------------------------- */

void FixHeatShells::init() {
  lookup_materials();
  collect_walls(true);
  if (model_.particle_particle || record_start_ >= 0) {
    if (!force->pair_match("gran", 0))
      error->fix_error(FLERR, this,
                       "particle_particle on needs a granular pair style "
                       "(pair_style gran ...), or set particle_particle off "
                       "(and no record)");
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
  if (record_start_ >= 0 && !recording_now_) {
    const bigint now = update->ntimestep;
    if (now > record_start_ && now < record_end_) {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "keyword 'record': this run starts at step %ld, inside the window "
                    "(%ld, %ld]; the window must start in this run (e.g. resume from "
                    "the restart at step %ld or earlier)",
                    static_cast<long>(now), static_cast<long>(record_start_),
                    static_cast<long>(record_end_), static_cast<long>(record_start_));
      error->fix_error(FLERR, this, msg);
    }
    if (now == record_start_) record_update();  // window opens at this run's start
  }
}

void FixHeatShells::export_temperature() {
  if (!temp_) return;
  const int n = model_.nshells;
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) temp_[i] = shells_[i][n - 1];
  fix_temp_->do_forward_comm();
}

void FixHeatShells::end_of_step() {
  const bigint steps = update->ntimestep - last_update_step_;
  if (steps <= 0) return;
  thermal_update(static_cast<double>(steps) * update->dt);
  record_update();  // before last_update_step_ moves: a frame needs its dt
  last_update_step_ = update->ntimestep;
}

/* ---------------------------------------------------------------------- */

// Conductances of particle i's current wall contacts, per wall, split into
// H_c and H_g (switches applied).  Contacts are those LIGGGHTS' wall fix
// resolved this step, after its own edge/corner/coplanar de-duplication.
// While recording, each contact's normal force is kept for the replay.
void FixHeatShells::sample_wall_contacts(int i, double *g_solid, double *g_gas,
                                         int &ncontacts) {
  const int itype = atom->type[i];
  const double r = atom->radius[i];
  double *xi = atom->x[i];
  for (size_t w = 0; w < walls_.size(); w++) {
    g_solid[w] = g_gas[w] = 0.0;
    FixContactHistoryMesh *hist = walls_[w].mesh->contactHistory();
    TriMesh *mesh = walls_[w].mesh->triMesh();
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
      const double F_n = model_.kn[itype][model_.walls[w].type] * (-dist);
      if (recording_now_) {
        hearth::WallContactEntry e = {atom->tag[i], static_cast<int32_t>(w), F_n};
        rec_walls_.push_back(e);
      }
      const hearth::ContactConductance h = model_.wall_contact(itype, r, static_cast<int>(w), F_n);
      g_solid[w] += h.solid;
      g_gas[w] += h.gas;
    }
  }
}

void FixHeatShells::thermal_update(double dt) {
  update_pointers();
  const int nlocal = atom->nlocal;
  const int n = model_.nshells;
  const int nwall = static_cast<int>(walls_.size());
  const int *mask = atom->mask;
  const int *type = atom->type;
  const int *tag = atom->tag;
  const double *radius = atom->radius;
  const double *rmass = atom->rmass;
  const bigint now = update->ntimestep;
  // this update belongs to the recorded window (record_start_, record_end_]
  recording_now_ = recording_now_ && now > record_start_ && now <= record_end_;
  rec_walls_.clear();
  rec_pairs_.clear();

  comm->forward_comm_fix(this);  // surface temperatures of ghost atoms

  q_pp_solid_.assign(nlocal, 0.0);
  q_pp_gas_.assign(nlocal, 0.0);
  n_pp_.assign(nlocal, 0);

  // Particle-particle exchange, explicit in both temperatures so that the
  // pair flux is antisymmetric and an isolated group conserves energy.
  double gross = 0.0;
  for (int k = 0; k < kContactStats; k++) stats_[k] = 0.0;
  if (model_.particle_particle || recording_now_) {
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
        const double F_n = model_.kn[type[i]][type[j]] * (radsum - std::sqrt(rsq));
        // a pair with a ghost partner is seen by both processes: record it once
        if (recording_now_ && (j < nlocal || tag[i] < tag[j])) {
          hearth::PairContactEntry e = {std::min(tag[i], tag[j]), std::max(tag[i], tag[j]), F_n};
          rec_pairs_.push_back(e);
        }
        if (!model_.particle_particle) continue;
        const hearth::ContactConductance h =
            model_.pair_contact(type[i], type[j], radius[i], radius[j], F_n);
        const double dT = shells_[j][n - 1] - shells_[i][n - 1];
        q_pp_solid_[i] += h.solid * dT;
        q_pp_gas_[i] += h.gas * dT;
        n_pp_[i]++;
        const double share = j < nlocal ? 1.0 : 0.5;  // a ghost pair is seen twice
        stats_[1] += share * h.total();
        stats_[3] += share;
        double g = 0.5 * std::fabs(h.total() * dT) * dt;
        if (j < nlocal) {
          q_pp_solid_[j] -= h.solid * dT;
          q_pp_gas_[j] -= h.gas * dT;
          n_pp_[j]++;
          g *= 2.0;
        }
        gross += g;
      }
    }
  }
  ledger_.slot[hearth::EnergyLedger::PP_GROSS] += gross;

  const double g_loss =
      model_.alpha_A > 0.0 ? model_.loss_conductance(static_cast<long>(group_count())) : 0.0;
  wall_g_.assign(2 * nwall, 0.0);
  double *g_solid = wall_g_.data(), *g_gas = wall_g_.data() + nwall;

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    int nwc = 0;
    sample_wall_contacts(i, g_solid, g_gas, nwc);
    for (int w = 0; w < nwall; w++) stats_[0] += g_solid[w] + g_gas[w];
    stats_[2] += nwc;
    hearth::particle_update(model_, dt, type[i], radius[i], rmass[i], g_solid, g_gas,
                            q_pp_solid_[i], q_pp_gas_[i], g_loss, nwc, n_pp_[i], shells_[i],
                            flows_[i], ledger_, scratch_);
  }
  ledger_dirty_ = true;
  export_temperature();
}

/* ------------------------------------------- steady-state replay recording */

namespace {

// Concatenation of every process's `local` on rank 0 (empty elsewhere).
template <class T>
std::vector<T> gather_to_root(MPI_Comm world, int me, int nprocs, const std::vector<T> &local) {
  const int bytes = static_cast<int>(local.size() * sizeof(T));
  std::vector<int> counts(nprocs, 0), displs(nprocs, 0);
  MPI_Gather(const_cast<int *>(&bytes), 1, MPI_INT, counts.data(), 1, MPI_INT, 0, world);
  std::vector<T> all;
  if (me == 0) {
    int total = 0;
    for (int p = 0; p < nprocs; p++) {
      displs[p] = total;
      total += counts[p];
    }
    all.resize(total / sizeof(T));
  }
  MPI_Gatherv(local.empty() ? NULL : const_cast<T *>(local.data()), bytes, MPI_BYTE,
              all.empty() ? NULL : all.data(), counts.data(), displs.data(), MPI_BYTE, 0, world);
  return all;
}

struct TaggedPosition {
  int32_t tag;
  double x[3];
};

bool by_tag_wall(const hearth::WallContactEntry &a, const hearth::WallContactEntry &b) {
  return a.tag != b.tag ? a.tag < b.tag : a.wall < b.wall;
}
bool by_tags(const hearth::PairContactEntry &a, const hearth::PairContactEntry &b) {
  return a.tag_i != b.tag_i ? a.tag_i < b.tag_i : a.tag_j < b.tag_j;
}
bool by_tag_position(const TaggedPosition &a, const TaggedPosition &b) { return a.tag < b.tag; }
bool by_tag_particle(const hearth::RecordedParticle &a, const hearth::RecordedParticle &b) {
  return a.tag < b.tag;
}

}  // namespace

void FixHeatShells::record_error(const std::string &what) const {
  error->one(FLERR, ("fix heat/shells record: " + what).c_str());
}

// Shells of the whole group in tag order and the global ledger, on rank 0.
hearth::ShellState FixHeatShells::gather_state() {
  const int n = model_.nshells;
  std::vector<double> local;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    local.push_back(atom->tag[i]);
    local.insert(local.end(), shells_[i], shells_[i] + n);
  }
  hearth::ShellState st;
  st.step = update->ntimestep;
  st.nshells = n;
  st.nwall = static_cast<int>(walls_.size());
  st.ledger = ledger_totals();
  st.ledger.resize(hearth::EnergyLedger::size(st.nwall));
  std::vector<double> all = gather_to_root(world, comm->me, comm->nprocs, local);
  if (comm->me != 0) return st;
  const size_t count = all.size() / (n + 1);
  std::vector<std::pair<int32_t, size_t> > order;
  for (size_t k = 0; k < count; k++)
    order.push_back(std::make_pair(static_cast<int32_t>(all[k * (n + 1)]), k));
  std::sort(order.begin(), order.end());
  for (size_t k = 0; k < count; k++) {
    st.tags.push_back(order[k].first);
    const double *T = &all[order[k].second * (n + 1) + 1];
    st.T.insert(st.T.end(), T, T + n);
  }
  return st;
}

// Contacts of this update (and positions if asked) from all processes.
void FixHeatShells::gather_frame(hearth::ContactFrame &frame, bool positions) {
  frame.walls = gather_to_root(world, comm->me, comm->nprocs, rec_walls_);
  frame.pairs = gather_to_root(world, comm->me, comm->nprocs, rec_pairs_);
  std::sort(frame.walls.begin(), frame.walls.end(), by_tag_wall);
  std::sort(frame.pairs.begin(), frame.pairs.end(), by_tags);
  frame.x.clear();
  if (!positions) return;
  std::vector<TaggedPosition> local;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    TaggedPosition p = {atom->tag[i], {atom->x[i][0], atom->x[i][1], atom->x[i][2]}};
    local.push_back(p);
  }
  std::vector<TaggedPosition> all = gather_to_root(world, comm->me, comm->nprocs, local);
  std::sort(all.begin(), all.end(), by_tag_position);
  for (size_t k = 0; k < all.size(); k++) frame.x.insert(frame.x.end(), all[k].x, all[k].x + 3);
}

// Called after every thermal update and at a run's setup: opens the window
// at record_start_ (header + start state), writes one frame per update inside
// it, closes it at record_end_ (end state; files renamed from .part).
void FixHeatShells::record_update() {
  if (record_start_ < 0) return;
  const bigint now = update->ntimestep;
  const std::string contacts = record_prefix_ + ".contacts";
  if (now == record_start_ && !recording_now_) {
    std::vector<hearth::RecordedParticle> local;
    for (int i = 0; i < atom->nlocal; i++) {
      if (!(atom->mask[i] & groupbit)) continue;
      hearth::RecordedParticle p = {atom->tag[i], atom->type[i], atom->radius[i], atom->rmass[i]};
      local.push_back(p);
    }
    hearth::ContactsHeader header;
    header.model = model_;
    header.timestep = update->dt;
    header.window_start_step = record_start_;
    header.particles = gather_to_root(world, comm->me, comm->nprocs, local);
    std::sort(header.particles.begin(), header.particles.end(), by_tag_particle);
    hearth::ShellState start = gather_state();
    if (comm->me == 0) {
      try {
        record_file_.reset(new hearth::BinaryFile(contacts + ".part", "wb"));
        hearth::write_contacts_header(*record_file_, header);
        hearth::write_state(record_prefix_ + ".start.state", start);
      } catch (const hearth::RecordError &e) {
        record_error(e.what());
      }
    }
    recording_now_ = true;
    return;
  }
  if (!recording_now_ || now <= record_start_ || now > record_end_) return;
  hearth::ContactFrame frame;
  frame.step = now;
  frame.dt = static_cast<double>(now - last_update_step_) * update->dt;
  const bool positions =
      now == record_end_ || (record_positions_ > 0 && now % record_positions_ == 0);
  gather_frame(frame, positions);
  const bool closing = now == record_end_;
  hearth::ShellState end;
  if (closing) end = gather_state();
  if (comm->me == 0) {
    try {
      hearth::write_frame(*record_file_, frame);
      if (closing) {
        record_file_->close();
        record_file_.reset();
        if (std::rename((contacts + ".part").c_str(), contacts.c_str()) != 0)
          throw hearth::RecordError(contacts + ": cannot rename from .part");
        hearth::write_state(record_prefix_ + ".end.state", end);
      }
    } catch (const hearth::RecordError &e) {
      record_error(e.what());
    }
  }
  if (closing) recording_now_ = false;
}

/* ---------------------------------------------------------------------- */

double FixHeatShells::compute_scalar() {
  update_pointers();  // per-atom arrays move when atoms migrate or grow
  double local[2] = {0.0, 0.0}, total[2];
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) {
      local[0] += shells_[i][model_.nshells - 1];
      local[1] += 1.0;
    }
  MPI_Allreduce(local, total, 2, MPI_DOUBLE, MPI_SUM, world);
  return total[1] > 0 ? total[0] / total[1] : 0.0;
}

// Global ledger totals: walls 0..M-1, then the EnergyLedger slots, then the
// contact statistics of the last update (not cumulative).  Reduced
// once per thermal update (all ranks call the outputs collectively), not once
// per vector element.
const std::vector<double> &FixHeatShells::ledger_totals() {
  if (!ledger_dirty_) return ledger_total_;
  std::vector<double> local = ledger_.flat();
  local.insert(local.end(), stats_, stats_ + kContactStats);
  ledger_total_.assign(local.size(), 0.0);
  MPI_Allreduce(const_cast<double *>(local.data()), ledger_total_.data(),
                static_cast<int>(local.size()), MPI_DOUBLE, MPI_SUM, world);
  ledger_dirty_ = false;
  return ledger_total_;
}

// 1..M: energy in from wall m [J]; M+1, M+2: all walls through H_c, H_g;
// M+3: energy lost by the loss term; M+4: net from particle-particle
// conduction (~0); M+5: change of stored heat; M+6: closure error
// (M+5) - (sum walls - loss + pp); M+7: gross particle-particle exchange.
// M+8..M+11 (last update, not cumulative): total wall conductance and pair
// conductance [W/K], number of wall contacts and of particle pairs in contact.
double FixHeatShells::compute_vector(int index) {
  const int nwall = static_cast<int>(walls_.size());
  const std::vector<double> &total = ledger_totals();
  if (index < nwall) return total[index];
  typedef hearth::EnergyLedger L;
  const double *slot = total.data() + nwall;
  switch (index - nwall) {
    case 0: return slot[L::WALL_SOLID];
    case 1: return slot[L::WALL_GAS];
    case 2: return slot[L::LOSS];
    case 3: return slot[L::PP_NET];
    case 4: return slot[L::STORED];
    case 5: {
      L global(nwall);
      global.assign(total.data(), nwall);
      return hearth::ledger_closure(global);
    }
    case 6: return slot[L::PP_GROSS];
    default: return slot[L::SLOTS + index - nwall - 7];
  }
  return 0.0;
}

/* ---------------------------------------------------------------------- */

void FixHeatShells::write_restart(FILE *fp) {
  const std::vector<double> &total = ledger_totals();
  if (comm->me != 0) return;
  std::vector<double> list;
  list.push_back(static_cast<double>(walls_.size()));
  list.push_back(model_.nshells);
  list.push_back(static_cast<double>(last_update_step_));
  list.insert(list.end(), total.begin(),
              total.begin() + hearth::EnergyLedger::size(static_cast<int>(walls_.size())));
  const int size = static_cast<int>(list.size() * sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list.data(), sizeof(double), list.size(), fp);
}

void FixHeatShells::restart(char *buf) {
  const double *list = reinterpret_cast<double *>(buf);
  const int nwall = static_cast<int>(list[0]);
  const int nsh = static_cast<int>(list[1]);
  if (nwall != static_cast<int>(walls_.size()) || nsh != model_.nshells) {
    char msg[256];
    std::snprintf(msg, sizeof(msg),
                  "restart file has %d wall(s) and %d shell(s), this fix %d and %d",
                  nwall, nsh, static_cast<int>(walls_.size()), model_.nshells);
    error->fix_error(FLERR, this, msg);
  }
  last_update_step_ = static_cast<bigint>(list[2]);
  // The global totals live on rank 0; other ranks start their share at 0.
  ledger_ = hearth::EnergyLedger(nwall);
  if (comm->me == 0) ledger_.assign(list + 3, nwall);
  ledger_dirty_ = true;
}

int FixHeatShells::pack_comm(int n, int *list, double *buf, int, int *) {
  for (int i = 0; i < n; i++) buf[i] = shells_[list[i]][model_.nshells - 1];
  return 1;  // LIGGGHTS 3.8: values per atom, not the buffer length
}

void FixHeatShells::unpack_comm(int n, int first, double *buf) {
  for (int i = 0; i < n; i++) shells_[first + i][model_.nshells - 1] = buf[i];
}
