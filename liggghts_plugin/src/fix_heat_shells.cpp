// fix heat/shells: parsing, setup (walls, materials, per-atom storage), the
// step hook, restart and communication.  The per-update loop over contacts is
// in fix_heat_shells_update.cpp, the replay recording in
// fix_heat_shells_record.cpp.
#include "fix_heat_shells.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_mesh_surface.h"
#include "fix_property_atom.h"
#include "fix_property_global.h"
#include "fix_wall_gran.h"
#include "force.h"
#include "group.h"
#include "modify.h"
#include "pair.h"
#include "primitive_wall.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {

// Default thermal sub-cycling interval in mechanical steps (see README.md,
// "every": chosen from the measurement recorded there).
const int kDefaultEvery = 100;
const int kDefaultShells = 10;  // conventions.md 3: 10 shells of 1 mm
// With cells, by default the conduction inside a particle runs every as many
// thermal updates as fit in 30 ms (the sources every update): 10 at the
// hearth deck's every 100 x 3e-5 s, against the surface cell's own
// conduction time of about 10 s (hearth_oriented.h).
const double kDefaultCellConductionInterval = 0.03;  // s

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
      nflow_cols_(0),
      ncells_(0),
      ncell_shells_(-1),
      cell_every_(0),
      cell_every_now_(1),
      last_conduct_step_(-1),
      fix_cells_(NULL),
      fix_orient_(NULL),
      cellT_(NULL),
      orient_(NULL),
      oprops_type_(-1),
      oprops_radius_(0.0),
      oprops_mass_(0.0),
      T_feed_(-1.0),
      discharge_z_(0.0),
      discharge_fp_(NULL),
      fix_feed_(NULL),
      feed_(NULL),
      started_(false),
      content_total_(0.0),
      count_total_(0.0),
      discharged_(0.0) {
  nevery = kDefaultEvery;
  for (int k = 0; k < hearth::CONTACT_STATS; k++) stats_[k] = 0.0;
  model_.nshells = kDefaultShells;
  model_.lambda_gas = -1.0;
  parse_arguments(narg, arg);

  if (!atom->radius_flag || !atom->rmass_flag)
    error->fix_error(FLERR, this,
                     "needs per-atom radius and mass: use atom_style granular (sphere)");

  // the walls' thermal data of every fix heat/walls defined so far
  for (int ifix = 0; ifix < modify->nfix; ifix++)
    if (is_word(modify->fix[ifix]->style, "heat/walls")) {
      char where[256];
      std::snprintf(where, sizeof(where), "again in fix heat/walls '%s'", modify->fix[ifix]->id);
      wall_tables_.merge(static_cast<FixHeatWalls *>(modify->fix[ifix])->tables(), error, this,
                         where);
    }
  collect_walls(false);
  ledger_ = hearth::EnergyLedger(static_cast<int>(walls_.size()));

  shells_id_ = std::string(id) + "_shells";
  flows_id_ = std::string(id) + "_flows";
  nflow_cols_ = hearth::flow_columns(static_cast<int>(walls_.size()));

  restart_global = 1;
  scalar_flag = 1;
  extscalar = 0;
  vector_flag = 1;
  // layout: hearth_outputs.def
  size_vector = static_cast<int>(walls_.size()) + hearth::LEDGER_COLUMNS + hearth::CONTACT_STATS;
  extvector = 1;
  global_freq = 1;
  // the surface temperature; with cells also the surface cells and the orientation
  comm_forward = 1 + (ncells_ > 0 ? ncells_ + 4 : 0);
}

FixHeatShells::~FixHeatShells() {
  if (discharge_fp_) std::fclose(discharge_fp_);
}

/* ---------------------------------------------------------------------- */

void FixHeatShells::value_error(const char *keyword, const char *range,
                                const char *given) const {
  FixHeatWalls::value_error(lmp, const_cast<FixHeatShells *>(this), keyword, range, given);
}

void FixHeatShells::parse_arguments(int narg, char **arg) {
  int iarg = 3;
  while (iarg < narg) {
    const int wall_args = FixHeatWalls::parse_keyword(lmp, this, iarg, narg, arg, wall_tables_);
    if (wall_args > 0) {
      iarg += wall_args;
      continue;
    }
    const char *key = arg[iarg];
    int nvalues = 1;
    if (is_word(key, "heat_loss")) nvalues = 2;
    if (is_word(key, "record")) nvalues = 3;
    if (is_word(key, "discharge_log")) nvalues = 2;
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
    } else if (is_word(key, "cells")) {
      ncells_ = force->inumeric(FLERR, v);
      if (ncells_ < 0 || ncells_ == 3 || ncells_ > 10000)
        value_error(key, "0 (the radial model), 1, 2 or 4..10000 surface cells per shell", v);
    } else if (is_word(key, "cell_shells")) {
      ncell_shells_ = force->inumeric(FLERR, v);
      if (ncell_shells_ < 1 || ncell_shells_ > 1000)
        value_error(key, "an integer number of outer shells with cells in [1, shells]", v);
    } else if (is_word(key, "heat_loss_share")) {
      if (is_word(v, "all")) model_.loss_exposed_only = false;
      else if (is_word(v, "exposed")) model_.loss_exposed_only = true;
      else value_error(key, "all (alpha*A over every particle) or exposed (over the particles "
                            "no other particle covers)", v);
    } else if (is_word(key, "cell_every")) {
      cell_every_ = force->inumeric(FLERR, v);
      if (cell_every_ < 1 || cell_every_ > 1000000)
        value_error(key, "an integer number of thermal updates in [1, 1000000] between the "
                         "conduction steps inside the particles", v);
    } else if (is_word(key, "feed_temperature")) {
      T_feed_ = force->numeric(FLERR, v);
      if (!(T_feed_ > 0.0)) value_error(key, "a temperature > 0 K of the particles that join", v);
    } else if (is_word(key, "discharge_log")) {
      discharge_path_ = v;
      discharge_z_ = force->numeric(FLERR, arg[iarg + 2]);
      if (!std::isfinite(discharge_z_))
        value_error(key, "a file, then a height [m] below which a particle is discharged "
                         "(second value)", arg[iarg + 2]);
    } else if (is_word(key, "export_temp")) {
      if (is_word(v, "yes")) export_temp_ = true;
      else if (is_word(v, "no")) export_temp_ = false;
      else value_error(key, "yes or no", v);
    } else {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "unknown keyword '%s' (accepted: initial_temperature, "
                    "gas_conductivity, shells, every, heat_loss, conductance, "
                    "particle_particle, export_temp, record, record_positions, cells, "
                    "cell_shells, cell_every, heat_loss_share, feed_temperature, "
                    "discharge_log, %s)",
                    key, FixHeatWalls::keyword_list());
      error->fix_error(FLERR, this, msg);
    }
    iarg += 1 + nvalues;
  }
  if (T0_ < 0.0)
    error->fix_error(FLERR, this,
                     "keyword 'initial_temperature' (K) is required");
  if (T_feed_ < 0.0) T_feed_ = T0_;   // default: joining particles as the initial bed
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
  if (ncell_shells_ < 0) ncell_shells_ = model_.nshells;   // default: every shell
  if (ncell_shells_ > model_.nshells) {
    char given[32];
    std::snprintf(given, sizeof(given), "%d", ncell_shells_);
    value_error("cell_shells", "an integer number of outer shells with cells in [1, shells]", given);
  }
  if (ncells_ > 0) cells_.reset(new hearth::SphereCells(ncells_));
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
  if (ncells_ > 0) cells_post_create(t0);
  feed_post_create();
}

int FixHeatShells::setmask() {
  // with cells: the rotation of every step is accumulated for the orientation
  return END_OF_STEP | (ncells_ > 0 ? FINAL_INTEGRATE : 0);
}

/* ---------------------------------------------------------------------- */

// Every mesh of every fix wall/gran is one heat partner with its own
// temperature, and so is every primitive wall, or each height zone of it
// (keyword wall_zones).  The list is fixed when this fix is created (the
// global vector has one entry per wall) and checked again at init.
void FixHeatShells::collect_walls(bool at_init) {
  std::vector<Wall> found;
  for (int ifix = 0; ifix < modify->nfix; ifix++) {
    Fix *f = modify->fix[ifix];
    if (std::strncmp(f->style, "wall/gran", 9) != 0) continue;
    FixWallGran *wall = static_cast<FixWallGran *>(f);
    if (!wall->is_mesh_wall()) {
      const FixHeatWalls::PrimitiveTable *table = wall_tables_.table(f->id);
      const int nzones = table ? static_cast<int>(table->temperatures.size()) : 1;
      for (int z = 0; z < nzones; z++) {
        Wall w;
        w.name = f->id;
        if (nzones > 1) {
          char suffix[32];
          std::snprintf(suffix, sizeof(suffix), " zone %d", z + 1);
          w.name += suffix;
        }
        w.mesh = NULL;
        w.primitive = wall;
        w.z_low = z > 0 ? table->limits[z - 1] : -HUGE_VAL;
        w.z_high = z < nzones - 1 ? table->limits[z] : HUGE_VAL;
        w.zone = z;
        found.push_back(w);
      }
      continue;
    }
    for (int m = 0; m < wall->n_meshes(); m++) {
      FixMeshSurface *mesh = wall->mesh_list()[m];
      bool dup = false;
      for (size_t w = 0; w < found.size(); w++) dup = dup || found[w].mesh == mesh;
      if (dup) continue;
      Wall w;
      w.name = mesh->id;
      w.mesh = mesh;
      w.primitive = NULL;
      w.z_low = -HUGE_VAL;
      w.z_high = HUGE_VAL;
      w.zone = 0;
      found.push_back(w);
    }
  }
  check_wall_keywords(found);
  if (!at_init) {
    walls_ = found;
    return;
  }
  bool same = found.size() == walls_.size();
  for (size_t w = 0; same && w < found.size(); w++) same = found[w].name == walls_[w].name;
  if (!same) {
    std::string before, now;
    for (size_t w = 0; w < walls_.size(); w++) before += " '" + walls_[w].name + "'";
    for (size_t w = 0; w < found.size(); w++) now += " '" + found[w].name + "'";
    char msg[1024];
    std::snprintf(msg, sizeof(msg),
                  "the walls changed since this fix was defined (then:%s; now:%s); "
                  "define every fix wall/gran before fix heat/shells",
                  before.empty() ? " none" : before.c_str(),
                  now.empty() ? " none" : now.c_str());
    error->fix_error(FLERR, this, msg);
  }
  walls_ = found;
  model_.walls.resize(found.size());
  for (size_t w = 0; w < found.size(); w++) {
    Wall &wall = walls_[w];
    hearth::ThermalWall &thermal = model_.walls[w];
    thermal.radius = wall_radius(wall);
    if (wall.primitive) {
      bool has_temp = false, unique = true;
      double own = 0.0;
      wall.primitive->wall_temperature_unique(has_temp, unique, own);
      const FixHeatWalls::PrimitiveTable *table = wall_tables_.table(wall.primitive->id);
      if (table && has_temp) {
        char msg[512];
        std::snprintf(msg, sizeof(msg),
                      "primitive wall '%s' has a temperature of its own (fix wall/gran ... "
                      "temperature %g) and one from this fix (wall_temperature or "
                      "wall_zones); give it once",
                      wall.primitive->id, own);
        error->fix_error(FLERR, this, msg);
      }
      thermal.type = wall.primitive->atom_type_wall();
      thermal.heated = table != NULL || has_temp;
      thermal.temperature = table ? table->temperatures[wall.zone] : has_temp ? own : 0.0;
      if (!thermal.heated)
        warn_adiabatic("primitive wall", wall.name, "keyword wall_temperature or wall_zones");
      continue;
    }
    ScalarContainer<double> *temp =
        wall.mesh->triMesh()->prop().getGlobalProperty<ScalarContainer<double> >("Temp");
    thermal.type = wall.mesh->atomTypeWall();
    thermal.heated = temp != NULL;
    thermal.temperature = temp ? (*temp)(0) : 0.0;
    if (!temp) warn_adiabatic("mesh", wall.name, "fix mesh/surface ... temperature T");
    if (!wall.mesh->contactHistory()) {
      char msg[512];
      std::snprintf(msg, sizeof(msg), "mesh '%s' keeps no contact history",
                    wall.name.c_str());
      error->fix_error(FLERR, this, msg);
    }
  }
}

// A wall without a temperature exchanges no heat: say so once (rank 0).
void FixHeatShells::warn_adiabatic(const char *kind, const std::string &name,
                                   const char *how) const {
  if (comm->me != 0) return;
  char msg[512];
  std::snprintf(msg, sizeof(msg),
                "fix heat/shells: %s '%s' has no temperature (%s); it is treated as adiabatic",
                kind, name.c_str(), how);
  error->warning(FLERR, msg);
}

// The keywords wall_temperature, wall_zones and wall_curvature name walls
// that exist, of the kind they apply to.
void FixHeatShells::check_wall_keywords(const std::vector<Wall> &found) const {
  std::string primitives, meshes;
  for (size_t w = 0; w < found.size(); w++) {
    if (found[w].primitive && (w == 0 || found[w - 1].primitive != found[w].primitive))
      primitives += std::string(" ") + found[w].primitive->id;
    if (found[w].mesh) meshes += " " + found[w].name;
  }
  if (primitives.empty()) primitives = " none";
  if (meshes.empty()) meshes = " none";
  char msg[1024];
  for (size_t k = 0; k < wall_tables_.primitives.size(); k++) {
    const std::string &id = wall_tables_.primitives[k].fix_id;
    bool ok = false;
    for (size_t w = 0; w < found.size(); w++)
      ok = ok || (found[w].primitive && id == found[w].primitive->id);
    if (ok) continue;
    const int ifix = modify->find_fix(id.c_str());
    if (ifix >= 0 && std::strncmp(modify->fix[ifix]->style, "wall/gran", 9) == 0)
      std::snprintf(msg, sizeof(msg),
                    "keyword wall_temperature/wall_zones: '%s' is a mesh wall; a mesh "
                    "gets its temperature from fix mesh/surface ... temperature T",
                    id.c_str());
    else
      std::snprintf(msg, sizeof(msg),
                    "keyword wall_temperature/wall_zones: no primitive fix wall/gran "
                    "'%s' defined before this fix (primitive walls:%s)",
                    id.c_str(), primitives.c_str());
    error->fix_error(FLERR, const_cast<FixHeatShells *>(this), msg);
  }
  for (size_t k = 0; k < wall_tables_.curvatures.size(); k++) {
    const std::string &id = wall_tables_.curvatures[k].id;
    bool ok = false;
    for (size_t w = 0; w < found.size(); w++)
      ok = ok || (found[w].mesh ? id == found[w].name : id == found[w].primitive->id);
    if (ok) continue;
    std::snprintf(msg, sizeof(msg),
                  "keyword wall_curvature: no wall '%s' (meshes:%s; primitive walls:%s)",
                  id.c_str(), meshes.c_str(), primitives.c_str());
    error->fix_error(FLERR, const_cast<FixHeatShells *>(this), msg);
  }
}

// Signed radius of eq. 7 for wall w: keyword wall_curvature, else flat for a
// mesh or a plane; a primitive cylinder is curved by its own radius, concave
// (the particles inside) unless wall_curvature gives +radius.
double FixHeatShells::wall_radius(const Wall &w) {
  const std::string id = w.mesh ? w.name : std::string(w.primitive->id);
  const FixHeatWalls::Curvature *given = wall_tables_.curvature(id);
  if (w.mesh) return given ? given->radius : 0.0;
  PrimitiveWall *pw = w.primitive->primitiveWall();
  char msg[512];
  if (pw->axis() < 0) {
    if (given && given->radius != 0.0) {
      std::snprintf(msg, sizeof(msg),
                    "keyword wall_curvature: primitive wall '%s' is a plane (flat); "
                    "got radius %g m", id.c_str(), given->radius);
      error->fix_error(FLERR, this, msg);
    }
    return 0.0;
  }
  // The cylinder's radius, read through the public contact function: its
  // axis passes through the point `centre`; a point 1 um off the axis
  // (inside) lies R - 1 um from the surface.
  double origin[3] = {0.0, 0.0, 0.0}, centre[3], delta[3];
  pw->calcRadialDistance(origin, centre);
  for (int d = 0; d < 3; d++) centre[d] = -centre[d];
  const double eps = 1.0e-6;
  double probe[3] = {centre[0], centre[1], centre[2]};
  probe[(pw->axis() + 1) % 3] += eps;
  const double R = pw->resolveContact(probe, 0.0, delta) + eps;
  if (!given) return -R;
  if (std::fabs(std::fabs(given->radius) - R) > 1.0e-9 * R) {
    std::snprintf(msg, sizeof(msg),
                  "keyword wall_curvature: primitive cylinder '%s' has radius %g m; got "
                  "%g (give +%g for particles outside, -%g inside)",
                  id.c_str(), R, given->radius, R, R);
    error->fix_error(FLERR, this, msg);
  }
  return given->radius;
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
  feed_ = fix_feed_->array_atom;
  if (ncells_ > 0) {
    cellT_ = fix_cells_->array_atom;
    orient_ = fix_orient_->array_atom;
  }
}

bigint FixHeatShells::group_count() const {
  long n_particles = 0, n_exposed = 0;
  count_exposed(false, n_particles, n_exposed);
  return n_particles;
}

void FixHeatShells::setup(int) {
  update_pointers();
  if (ncells_ > 0) {   // cell_every given, or the default: the updates that fit in 30 ms
    const int fit = static_cast<int>(kDefaultCellConductionInterval / (nevery * update->dt) + 1e-9);
    cell_every_now_ = cell_every_ > 0 ? cell_every_ : (fit > 1 ? fit : 1);
  }
  if (group_count() == 0) {
    char msg[256];
    std::snprintf(msg, sizeof(msg), "group '%s' holds no atoms", group->names[igroup]);
    error->fix_error(FLERR, this, msg);
  }
  // eq. 7 with a concave wall needs |R_w| > r_p
  double r_local = 0.0, r_max = 0.0;
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) r_local = std::max(r_local, atom->radius[i]);
  MPI_Allreduce(&r_local, &r_max, 1, MPI_DOUBLE, MPI_MAX, world);
  for (size_t w = 0; w < walls_.size(); w++) {
    const double R = model_.walls[w].radius;
    if (R < 0.0 && -R <= r_max) {
      char msg[512];
      std::snprintf(msg, sizeof(msg),
                    "wall '%s' is concave with radius %g m, not larger than the largest "
                    "particle radius %g m (eq. 7 needs |R_w| > r_p)",
                    walls_[w].name.c_str(), -R, r_max);
      error->fix_error(FLERR, this, msg);
    }
  }
  if (last_update_step_ < 0 || last_update_step_ > update->ntimestep)
    last_update_step_ = update->ntimestep;
  if (last_conduct_step_ < 0 || last_conduct_step_ > update->ntimestep)
    last_conduct_step_ = last_update_step_;
  feed_setup();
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

// Restart layout: -(walls + 1) (a negative first value: the layout with the
// turnover, issue 19), the shell count (negative with cells), the last
// update's step, [cells: cell count, cell shells, last conduction step], the
// ledger (EnergyLedger::flat), then the turnover state (started, the group's
// content and count after the last update, the particles logged).  A file
// with a positive first value is the layout before: its ledger lacks the
// turnover slots and the atoms present at the first setup are the initial bed.
void FixHeatShells::write_restart(FILE *fp) {
  const std::vector<double> &total = ledger_totals();
  if (comm->me != 0) return;
  std::vector<double> list;
  list.push_back(-static_cast<double>(walls_.size() + 1));
  // the cell model marks itself by a negative shell count and adds its cell count
  list.push_back(ncells_ > 0 ? -model_.nshells : model_.nshells);
  list.push_back(static_cast<double>(last_update_step_));
  if (ncells_ > 0) {
    list.push_back(ncells_);
    list.push_back(ncell_shells_);
    list.push_back(static_cast<double>(last_conduct_step_));   // the conduction's phase
  }
  list.insert(list.end(), total.begin(),
              total.begin() + hearth::EnergyLedger::size(static_cast<int>(walls_.size())));
  list.push_back(started_ ? 1.0 : 0.0);
  list.push_back(content_total_);
  list.push_back(count_total_);
  list.push_back(discharged_);
  const int size = static_cast<int>(list.size() * sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list.data(), sizeof(double), list.size(), fp);
}

void FixHeatShells::restart(char *buf) {
  const double *list = reinterpret_cast<double *>(buf);
  const bool turnover = list[0] < 0.0;
  const int nwall = static_cast<int>(turnover ? -list[0] - 1 : list[0]);
  const int nsh = static_cast<int>(std::fabs(list[1]));
  const int ncells = list[1] < 0 ? static_cast<int>(list[3]) : 0;
  const int ncs = list[1] < 0 ? static_cast<int>(list[4]) : 0;
  if (nwall != static_cast<int>(walls_.size()) || nsh != model_.nshells || ncells != ncells_ ||
      (ncells > 0 && ncs != ncell_shells_)) {
    char msg[256];
    std::snprintf(msg, sizeof(msg),
                  "restart file has %d wall(s), %d shell(s) and %d cell(s) in %d shell(s), "
                  "this fix %d, %d and %d in %d",
                  nwall, nsh, ncells, ncs, static_cast<int>(walls_.size()), model_.nshells,
                  ncells_, ncells_ > 0 ? ncell_shells_ : 0);
    error->fix_error(FLERR, this, msg);
  }
  last_update_step_ = static_cast<bigint>(list[2]);
  if (ncells > 0) last_conduct_step_ = static_cast<bigint>(list[5]);
  const double *ledger = list + (ncells > 0 ? 6 : 3);
  const int nslots = turnover ? hearth::EnergyLedger::SLOTS : hearth::EnergyLedger::BATCH_SLOTS;
  // The global totals live on rank 0; other ranks start their share at 0.
  ledger_ = hearth::EnergyLedger(nwall);
  if (comm->me == 0) ledger_.assign(ledger, nwall, nslots);
  ledger_dirty_ = true;
  if (turnover) {
    const double *t = ledger + nwall + nslots;
    started_ = t[0] != 0.0;
    content_total_ = t[1];
    count_total_ = t[2];
    discharged_ = t[3];
  }
}

int FixHeatShells::pack_comm(int n, int *list, double *buf, int, int *) {
  if (ncells_ > 0) return cells_pack_comm(n, list, buf);
  for (int i = 0; i < n; i++) buf[i] = shells_[list[i]][model_.nshells - 1];
  return 1;  // LIGGGHTS 3.8: values per atom, not the buffer length
}

void FixHeatShells::unpack_comm(int n, int first, double *buf) {
  if (ncells_ > 0) {
    cells_unpack_comm(n, first, buf);
    return;
  }
  for (int i = 0; i < n; i++) shells_[first + i][model_.nshells - 1] = buf[i];
}
