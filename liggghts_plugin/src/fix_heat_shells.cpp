// fix heat/shells: parsing, setup, the step hook, restart and communication.
// Walls and materials: fix_heat_shells_walls.cpp; one thermal update:
// fix_heat_shells_update.cpp.
#include "fix_heat_shells.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_property_atom.h"
#include "force.h"
#include "group.h"
#include "modify.h"
#include "neighbor.h"
#include "pair.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {

// Default thermal sub-cycling intervals in mechanical steps (README.md,
// "Sub-cycling": chosen from the measurements recorded there), and with cells,
// whose update costs about nine times the radial one's (cases/validation/VALIDATION.md,
// "Sub-cycling the cells"); the same as cases/parameters.py THERMAL_EVERY(_CELLS).
const int kDefaultEvery = 100;
const int kDefaultEveryCells = 500;
const int kDefaultShells = 10;  // conventions.md 3: 10 shells of 1 mm

bool is_word(const char *a, const char *b) { return std::strcmp(a, b) == 0; }

// A time-step count given as a number: -1 (rejected by the caller) unless a
// whole number (force->numeric reads doubles; steps < 2^53 are exact).
bigint step_value(double v) {
  return v == std::floor(v) && std::fabs(v) < 9.0e15 ? static_cast<bigint>(v) : -1;
}

// The keywords besides the wall keywords (FixHeatWalls) and their value counts.
struct Keyword {
  const char *name;
  int values;
};
const Keyword kKeywords[] = {{"initial_temperature", 1},
                             {"type_temperature", 2},
                             {"gas_conductivity", 1},
                             {"shells", 1},
                             {"every", 1},
                             {"heat_loss", 2},
                             {"conductance", 1},
                             {"particle_particle", 1},
                             {"near_contact", 1},
                             {"export_temp", 1},
                             {"record", 3},
                             {"record_positions", 1},
                             {"cells", 1},
                             {"cell_shells", 1},
                             {"cell_every", 1},
                             {"heat_loss_share", 1},
                             {"feed_temperature", 1},
                             {"feed_stream", 1},
                             {"discharge_log", 2},
                             {"join_log", 1}};

// Restart layouts, told apart by the first value:
//   5 (written now): as 4, the turnover state ending with the feed stream's
//     rows taken;
//   4: as 3 with the near-contact slots of the ledger;
//   3: kLayoutMark - 3, the wall count, the model's tag (the
//     shell count, negative with cells), the last update's step, the model's
//     values, the ledger (EnergyLedger::flat), then the turnover state
//     (started, the particles logged);
//   2: -(walls + 1), then as 3 but the turnover state also holds the group's
//     content and count after the last update (measured again at setup);
//   1 (before the turnover): walls >= 0, then as 2 without the turnover
//     slots of the ledger and the turnover state; its atoms are the initial bed.
const double kLayoutMark = -1.0e9;
const int kLayout = 5;

}  // namespace

/* ---------------------------------------------------------------------- */

FixHeatShells::FixHeatShells(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg),
      T0_(-1.0),
      export_temp_(true),
      last_update_step_(-1),
      ledger_dirty_(true),
      fix_flows_(NULL),
      fix_temp_(NULL),
      fix_mean_(NULL),
      flows_(NULL),
      temp_(NULL),
      mean_(NULL),
      nflow_cols_(0) {
  nevery = 0;  // not given: the model's default (check_arguments)
  for (int k = 0; k < hearth::CONTACT_STATS; k++) stats_[k] = 0.0;
  model_.nshells = kDefaultShells;
  model_.lambda_gas = -1.0;
  model_options_.ncells = 0;
  model_options_.cell_shells = -1;
  model_options_.cell_every = 0;
  record_options_.start = record_options_.end = -1;
  record_options_.positions = 0;
  feed_options_.T_feed = -1.0;
  feed_options_.discharge_z = 0.0;
  parse_arguments(narg, arg);
  particles_.reset(HeatParticleModel::create(this, model_, model_options_));
  recorder_.reset(new HeatRecorder(this, record_options_));
  feed_.reset(new HeatFeed(this, feed_options_, T0_));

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
  // near contacts: LIGGGHTS' contact distance factor (as cohesion models
  // raise it) makes the pair and mesh neighbour lists and the mesh contact
  // histories hold every surface closer than near_cutoff times the radius;
  // pair_gran reads it when it sets its cutoffs, after this constructor
  if (model_.near_cutoff > 0.0) neighbor->register_contact_dist_factor(1.0 + model_.near_cutoff);
  ledger_ = hearth::EnergyLedger(nwalls());
  nflow_cols_ = hearth::flow_columns(nwalls());

  restart_global = 1;
  scalar_flag = 1;
  extscalar = 0;
  vector_flag = 1;
  // layout: hearth_outputs.def
  size_vector = nwalls() + hearth::LEDGER_COLUMNS + hearth::CONTACT_STATS;
  extvector = 1;
  global_freq = 1;
  comm_forward = particles_->comm_values();
}

FixHeatShells::~FixHeatShells() {}

/* ------------------------------------------------------------- parsing */

void FixHeatShells::value_error(const char *keyword, const char *range, const char *given) const {
  FixHeatWalls::value_error(lmp, const_cast<FixHeatShells *>(this), keyword, range, given);
}

// Values of keyword `key` (-1: not a keyword of this fix).
int FixHeatShells::keyword_values(const char *key) const {
  for (size_t k = 0; k < sizeof(kKeywords) / sizeof(kKeywords[0]); k++)
    if (is_word(key, kKeywords[k].name)) return kKeywords[k].values;
  return -1;
}

void FixHeatShells::unknown_keyword(const char *key) const {
  std::string accepted;
  for (size_t k = 0; k < sizeof(kKeywords) / sizeof(kKeywords[0]); k++)
    accepted += std::string(kKeywords[k].name) + ", ";
  char msg[1024];
  std::snprintf(msg, sizeof(msg), "unknown keyword '%s' (accepted: %s%s)", key, accepted.c_str(),
                FixHeatWalls::keyword_list());
  error->fix_error(FLERR, const_cast<FixHeatShells *>(this), msg);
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
    const int nvalues = keyword_values(key);
    if (nvalues < 0) unknown_keyword(key);
    if (iarg + nvalues >= narg) {
      char msg[256];
      std::snprintf(msg, sizeof(msg), "keyword '%s' needs %d value(s)", key, nvalues);
      error->fix_error(FLERR, this, msg);
    }
    char **v = arg + iarg + 1;
    if (!parse_thermal(key, v) && !parse_model(key, v)) parse_output(key, v);
    iarg += 1 + nvalues;
  }
  check_arguments();
}

// The thermal model's keywords.
bool FixHeatShells::parse_thermal(const char *key, char **v) {
  if (is_word(key, "initial_temperature")) {
    T0_ = force->numeric(FLERR, v[0]);
    if (!(T0_ > 0.0)) value_error(key, "a temperature > 0 K", v[0]);
  } else if (is_word(key, "type_temperature")) {
    const int t = force->inumeric(FLERR, v[0]);
    if (t < 1 || t > atom->ntypes) {
      char range[64];
      std::snprintf(range, sizeof(range), "an atom type in [1, %d] (first value)", atom->ntypes);
      value_error(key, range, v[0]);
    }
    const double T = force->numeric(FLERR, v[1]);
    if (!(T > 0.0)) value_error(key, "a temperature > 0 K (second value)", v[1]);
    for (size_t k = 0; k < type_T0_.size(); k++)
      if (type_T0_[k].first == t) value_error(key, "each atom type once", v[0]);
    type_T0_.push_back(std::make_pair(t, T));
  } else if (is_word(key, "gas_conductivity")) {
    model_.lambda_gas = force->numeric(FLERR, v[0]);
    if (!(model_.lambda_gas >= 0.0)) value_error(key, "a conductivity >= 0 W/(m K)", v[0]);
  } else if (is_word(key, "every")) {
    nevery = force->inumeric(FLERR, v[0]);
    if (nevery < 1) value_error(key, "an integer interval >= 1 time step", v[0]);
  } else if (is_word(key, "heat_loss")) {
    model_.alpha_A = force->numeric(FLERR, v[0]);
    if (!(model_.alpha_A >= 0.0))
      value_error(key, "a bed-wide alpha*A >= 0 W/K (first value)", v[0]);
    model_.T_ambient = force->numeric(FLERR, v[1]);
    if (!(model_.T_ambient > 0.0))
      value_error(key, "an ambient temperature > 0 K (second value)", v[1]);
  } else if (is_word(key, "heat_loss_share")) {
    if (is_word(v[0], "all"))
      model_.loss_exposed_only = false;
    else if (is_word(v[0], "exposed"))
      model_.loss_exposed_only = true;
    else
      value_error(key,
                  "all (alpha*A over every particle) or exposed (over the particles "
                  "no other particle covers)",
                  v[0]);
  } else if (is_word(key, "conductance")) {  // the switches of eq. 3, in model_
    const bool total = is_word(v[0], "total"), solid = is_word(v[0], "solid"),
               gas = is_word(v[0], "gas");
    if (!total && !solid && !gas)
      value_error(key, "one of total (H_c+H_g), solid (H_c), gas (H_g)", v[0]);
    model_.use_solid = !gas;
    model_.use_gas = !solid;
  } else if (is_word(key, "near_contact")) {
    model_.near_cutoff = force->numeric(FLERR, v[0]);
    if (!(model_.near_cutoff >= 0.0 && model_.near_cutoff <= hearth::kNearCutoffMax))
      value_error(key,
                  "a cutoff gap over the smaller radius in [0, 1] (0: off; the gas lens of "
                  "surfaces closer than it)",
                  v[0]);
  } else if (is_word(key, "particle_particle")) {
    if (is_word(v[0], "on"))
      model_.particle_particle = true;
    else if (is_word(v[0], "off"))
      model_.particle_particle = false;
    else
      value_error(key, "on or off", v[0]);
  } else {
    return false;
  }
  return true;
}

// The particle model's keywords.
bool FixHeatShells::parse_model(const char *key, char **v) {
  ParticleModelOptions &o = model_options_;
  if (is_word(key, "shells")) {
    model_.nshells = force->inumeric(FLERR, v[0]);
    if (model_.nshells < 1 || model_.nshells > 1000)
      value_error(key, "an integer number of shells in [1, 1000]", v[0]);
  } else if (is_word(key, "cells")) {
    o.ncells = force->inumeric(FLERR, v[0]);
    if (o.ncells < 0 || o.ncells == 3 || o.ncells > hearth::kMaxCells)
      value_error(key,
                  ("0 (the radial model), 1, 2 or 4.." + std::to_string(hearth::kMaxCells) +
                   " surface cells per shell")
                      .c_str(),
                  v[0]);
  } else if (is_word(key, "cell_shells")) {
    o.cell_shells = force->inumeric(FLERR, v[0]);
    if (o.cell_shells < 1 || o.cell_shells > 1000)
      value_error(key, "an integer number of outer shells with cells in [1, shells]", v[0]);
  } else if (is_word(key, "cell_every")) {
    o.cell_every = force->inumeric(FLERR, v[0]);
    if (o.cell_every < 1 || o.cell_every > 1000000)
      value_error(key,
                  "an integer number of thermal updates in [1, 1000000] between the "
                  "conduction steps inside the particles",
                  v[0]);
  } else {
    return false;
  }
  return true;
}

// The outputs' and the turnover's keywords (the last group: every keyword
// of kKeywords is one of the three).
bool FixHeatShells::parse_output(const char *key, char **v) {
  RecordOptions &r = record_options_;
  if (is_word(key, "record")) {
    r.prefix = v[0];
    r.start = step_value(force->numeric(FLERR, v[1]));
    r.end = step_value(force->numeric(FLERR, v[2]));
    if (r.start < 0) value_error(key, "a window start step >= 0 (second value)", v[1]);
    if (r.end <= r.start)
      value_error(key, "a window end step > the start step (third value)", v[2]);
  } else if (is_word(key, "record_positions")) {
    r.positions = step_value(force->numeric(FLERR, v[0]));
    if (r.positions < 0) value_error(key, "an interval >= 0 time steps (0: no positions)", v[0]);
  } else if (is_word(key, "feed_temperature")) {
    feed_options_.T_feed = force->numeric(FLERR, v[0]);
    feed_options_.given = true;
    if (!(feed_options_.T_feed > 0.0))
      value_error(key, "a temperature > 0 K of the particles that join", v[0]);
  } else if (is_word(key, "feed_stream")) {
    feed_options_.stream_path = v[0];
    feed_options_.given = true;
  } else if (is_word(key, "discharge_log")) {
    feed_options_.discharge_path = v[0];
    feed_options_.given = true;
    feed_options_.discharge_z = force->numeric(FLERR, v[1]);
    if (!std::isfinite(feed_options_.discharge_z))
      value_error(key,
                  "a file, then a height [m] below which a particle is discharged "
                  "(second value)",
                  v[1]);
  } else if (is_word(key, "join_log")) {
    feed_options_.join_path = v[0];
  } else if (is_word(key, "export_temp")) {
    if (is_word(v[0], "yes"))
      export_temp_ = true;
    else if (is_word(v[0], "no"))
      export_temp_ = false;
    else
      value_error(key, "yes or no", v[0]);
  } else {
    return false;
  }
  return true;
}

// What the keywords must state together; the defaults that depend on others.
void FixHeatShells::check_arguments() {
  const RecordOptions &r = record_options_;
  if (nevery == 0) nevery = model_options_.ncells > 0 ? kDefaultEveryCells : kDefaultEvery;
  if (T0_ < 0.0) error->fix_error(FLERR, this, "keyword 'initial_temperature' (K) is required");
  if (feed_options_.T_feed > 0.0 && !feed_options_.stream_path.empty())
    error->fix_error(FLERR, this,
                     "keywords 'feed_temperature' and 'feed_stream' both name what a joining "
                     "particle starts with; give one");
  if (!feed_options_.stream_path.empty() &&
      feed_options_.stream_path == feed_options_.discharge_path)
    error->fix_error(FLERR, this,
                     "keywords 'feed_stream' and 'discharge_log' name the same file; a floor "
                     "feeds from another floor's log");
  const std::string &join = feed_options_.join_path;
  if (!join.empty() && !feed_options_.given)
    error->fix_error(FLERR, this,
                     "keyword 'join_log' belongs to a fed floor: give 'feed_temperature', "
                     "'feed_stream' or 'discharge_log' too");
  if (!join.empty() && (join == feed_options_.stream_path || join == feed_options_.discharge_path))
    error->fix_error(FLERR, this,
                     "keyword 'join_log' names the file of 'feed_stream' or 'discharge_log'; "
                     "give it its own");
  if (feed_options_.T_feed < 0.0) feed_options_.T_feed = T0_;  // as the initial bed
  if (r.start >= 0 && (r.start % nevery || r.end % nevery)) {
    char msg[256];
    std::snprintf(msg, sizeof(msg),
                  "keyword 'record': window steps %ld and %ld must be multiples of "
                  "'every' (%d), so that thermal updates fall on them",
                  static_cast<long>(r.start), static_cast<long>(r.end), nevery);
    error->fix_error(FLERR, this, msg);
  }
  if (r.positions > 0 && r.positions % nevery) {
    char msg[256];
    std::snprintf(msg, sizeof(msg),
                  "keyword 'record_positions' (%ld steps) must be a multiple of 'every' (%d)",
                  static_cast<long>(r.positions), nevery);
    error->fix_error(FLERR, this, msg);
  }
  if (model_.lambda_gas < 0.0)
    error->fix_error(FLERR, this, "keyword 'gas_conductivity' (W/(m K)) is required");
  int &cell_shells = model_options_.cell_shells;
  if (cell_shells < 0) cell_shells = model_.nshells;  // default: every shell
  if (cell_shells > model_.nshells) {
    char given[32];
    std::snprintf(given, sizeof(given), "%d", cell_shells);
    value_error("cell_shells", "an integer number of outer shells with cells in [1, shells]",
                given);
  }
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
  particles_->create_shells(t0);
  // Heat flows of the last thermal update: not restarted, not communicated.
  fix_flows_ = add_property_atom(std::string(id) + "_flows", true,
                                 std::vector<std::string>(nflow_cols_, "0"), false, false);
  // Each particle's volume-mean temperature (its heat content), for dumps:
  // recomputed from the shells at setup and every update, so not restarted.
  fix_mean_ = add_property_atom(std::string(id) + "_mean", false, std::vector<std::string>(1, t0),
                                false, false);
  // A mesh with a temperature switches on fix wall/gran's own (overlap-area)
  // wall heat flux, which then requires the per-atom properties Temp and
  // heatFlux.  Nothing integrates that heatFlux; this fix computes the wall
  // heat itself.  Temp carries the exporting instance's surface temperature.
  fix_temp_ = static_cast<FixPropertyAtom *>(
      modify->find_fix_property("Temp", "property/atom", "scalar", 0, 0, style, false));
  if (!fix_temp_)
    fix_temp_ = add_property_atom("Temp", false, std::vector<std::string>(1, t0), true, true);
  if (!modify->find_fix_property("heatFlux", "property/atom", "scalar", 0, 0, style, false))
    add_property_atom("heatFlux", false, std::vector<std::string>(1, "0"), false, false);
  particles_->create_storage(t0);
  feed_->post_create();
}

int FixHeatShells::setmask() { return END_OF_STEP | particles_->mask(); }

/* ---------------------------------------------------------------------- */

void FixHeatShells::init() {
  lookup_materials();
  collect_walls(true);
  if (model_.particle_particle || record_options_.start >= 0) {
    if (!force->pair_match("gran", 0))
      error->fix_error(FLERR, this,
                       "particle_particle on needs a granular pair style "
                       "(pair_style gran ...), or set particle_particle off "
                       "(and no record)");
    if (force->newton_pair)
      error->fix_error(FLERR, this, "needs newton off (granular pair styles use it)");
  }
  // near contacts need the neighbour lists this fix asked for (a later
  // neigh_modify contact_distance_factor may have lowered them)
  if (model_.near_cutoff > 0.0 && neighbor->contactDistanceFactor < 1.0 + model_.near_cutoff) {
    char msg[512];
    std::snprintf(msg, sizeof(msg),
                  "near_contact %g needs LIGGGHTS' contact distance factor >= %g so that the "
                  "neighbour lists hold every near pair, but it is %g (neigh_modify "
                  "contact_distance_factor lowered it: remove that, or set it >= %g)",
                  model_.near_cutoff, 1.0 + model_.near_cutoff, neighbor->contactDistanceFactor,
                  1.0 + model_.near_cutoff);
    error->fix_error(FLERR, this, msg);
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
  particles_->update_pointers();
  flows_ = fix_flows_->array_atom;
  temp_ = export_temp_ ? fix_temp_->vector_atom : NULL;
  mean_ = fix_mean_->vector_atom;
  feed_->update_pointers();
}

void FixHeatShells::setup(int) {
  update_pointers();
  if (group_count() == 0) {
    char msg[256];
    std::snprintf(msg, sizeof(msg), "group '%s' holds no atoms", group->names[igroup]);
    error->fix_error(FLERR, this, msg);
  }
  check_concave_walls();
  wall_facet_lookup();
  if (last_update_step_ < 0 || last_update_step_ > update->ntimestep)
    last_update_step_ = update->ntimestep;
  particles_->setup(nevery, update->dt, last_update_step_);
  if (!feed_->started()) start_type_temperatures();  // a fresh start, not a restart
  feed_->setup();
  export_temperature();
  recorder_->setup();
}

// The types of keyword type_temperature start at their own temperature, in
// every shell and cell, at the first setup (before the ledger's contents are
// measured, so that it books only what happens from t = 0 on).
void FixHeatShells::start_type_temperatures() {
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    for (size_t k = 0; k < type_T0_.size(); k++)
      if (atom->type[i] == type_T0_[k].first) particles_->set_temperature(i, type_T0_[k].second);
  }
}

void FixHeatShells::export_temperature() {
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) mean_[i] = particles_->mean_temperature(i);
  if (!temp_) return;
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) temp_[i] = particles_->surface_temperature(i);
  fix_temp_->do_forward_comm();
}

void FixHeatShells::end_of_step() {
  const bigint steps = update->ntimestep - last_update_step_;
  if (steps <= 0) return;
  thermal_update(static_cast<double>(steps) * update->dt);
  recorder_->after_update(
      last_update_step_);  // before last_update_step_ moves: a frame needs its dt
  last_update_step_ = update->ntimestep;
}

void FixHeatShells::final_integrate() { particles_->final_integrate(); }

/* ---------------------------------------------------------------------- */

FixHeatShells::Turnover FixHeatShells::turnover() {
  const std::vector<double> &total = ledger_totals();
  typedef hearth::EnergyLedger E;
  Turnover t = {total[nwalls() + E::N_CHARGED], total[nwalls() + E::N_GONE], feed_->discharged()};
  return t;
}

/* ---------------------------------------------------------------------- */

// The layouts: kLayoutMark above.
void FixHeatShells::write_restart(FILE *fp) {
  const std::vector<double> &total = ledger_totals();
  if (comm->me != 0) return;
  std::vector<double> list;
  list.push_back(kLayoutMark - kLayout);
  list.push_back(nwalls());
  list.push_back(particles_->restart_tag());
  list.push_back(static_cast<double>(last_update_step_));
  particles_->write_restart(list);
  list.insert(list.end(), total.begin(), total.begin() + hearth::EnergyLedger::size(nwalls()));
  list.push_back(feed_->started() ? 1.0 : 0.0);
  list.push_back(feed_->discharged());
  list.push_back(static_cast<double>(feed_->stream_taken()));
  const int size = static_cast<int>(list.size() * sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list.data(), sizeof(double), list.size(), fp);
}

void FixHeatShells::restart(char *buf) {
  const double *list = reinterpret_cast<double *>(buf);
  int layout = list[0] >= 0.0 ? 1 : 2;
  if (list[0] <= kLayoutMark + 0.5)
    layout = static_cast<int>(std::floor(kLayoutMark - list[0] + 0.5));
  if (layout > kLayout) {
    char msg[256];
    std::snprintf(msg, sizeof(msg),
                  "restart file holds this fix's state in layout %d; this build reads "
                  "layouts 1 to %d (write it again with the build that wrote it, or start "
                  "from data)",
                  layout, kLayout);
    error->fix_error(FLERR, this, msg);
  }
  // layouts 3 and 4 have the wall count after the mark; 1 and 2 encode it in the first value
  const int nwall = static_cast<int>(layout >= 3 ? list[1] : layout == 2 ? -list[0] - 1 : list[0]);
  const double *p = list + (layout >= 3 ? 2 : 1);
  const int tag = static_cast<int>(p[0]);
  const bigint step = static_cast<bigint>(p[1]);
  const double *model_values = p + 2;
  int nsh = 0, ncells = 0, ncs = 0, nvalues = 0, my_cells = 0, my_cs = 0;
  HeatParticleModel::decode_restart(tag, model_values, nsh, ncells, ncs, nvalues);
  particles_->cell_dims(my_cells, my_cs);
  if (nwall != nwalls() || nsh != model_.nshells || ncells != my_cells || ncs != my_cs) {
    char msg[256];
    std::snprintf(msg, sizeof(msg),
                  "restart file has %d wall(s), %d shell(s) and %d cell(s) in %d shell(s), "
                  "this fix %d, %d and %d in %d",
                  nwall, nsh, ncells, ncs, nwalls(), model_.nshells, my_cells, my_cs);
    error->fix_error(FLERR, this, msg);
  }
  last_update_step_ = step;
  particles_->read_restart(model_values);
  const double *ledger = model_values + nvalues;
  typedef hearth::EnergyLedger L;
  const int nslots = layout >= 4 ? L::SLOTS : layout >= 2 ? L::TURNOVER_SLOTS : L::BATCH_SLOTS;
  // The global totals live on rank 0; other ranks start their share at 0.
  ledger_ = hearth::EnergyLedger(nwall);
  if (comm->me == 0) ledger_.assign(ledger, nwall, nslots);
  ledger_dirty_ = true;
  // the turnover state (layout 2 also held the group's content and count,
  // which setup measures again)
  const double *t = ledger + nwall + nslots;
  if (layout >= 3) feed_->restore(t[0] != 0.0, t[1], layout >= 5 ? static_cast<long>(t[2]) : 0);
  if (layout == 2) feed_->restore(t[0] != 0.0, t[3], 0);
}

int FixHeatShells::pack_comm(int n, int *list, double *buf, int, int *) {
  particles_->pack_comm(n, list, buf);
  return particles_->comm_values();  // LIGGGHTS 3.8: values per atom, not the buffer length
}

void FixHeatShells::unpack_comm(int n, int first, double *buf) {
  particles_->unpack_comm(n, first, buf);
}
