// fix heat/shells: particles that join and leave the group (heat_feed.h).
#include "heat_feed.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_heat_shells.h"
#include "fix_property_atom.h"
#include "heat_particle_model.h"
#include "update.h"

using namespace LAMMPS_NS;

namespace {
// Columns of the property ID_feed: the step of the first update that saw the
// atom (-1: not yet), its heat content at the last update relative to the
// initial temperature [J], and 1 once it is in the discharge log.
const int kSeen = 0, kContent = 1, kLogged = 2, kFeedColumns = 3;
// Values per discharge-log row gathered to rank 0.
const int kLogValues = 5;
}  // namespace

HeatFeed::HeatFeed(FixHeatShells *fix, const FeedOptions &o, double T0)
    : Pointers(fix->lammps()),
      fix_(fix),
      o_(o),
      T0_(T0),
      discharge_fp_(NULL),
      fix_feed_(NULL),
      feed_(NULL),
      started_(false),
      content_total_(0.0),
      count_total_(0.0),
      discharged_(0.0) {}

HeatFeed::~HeatFeed() {
  if (discharge_fp_) std::fclose(discharge_fp_);
}

void HeatFeed::update_pointers() { feed_ = fix_feed_->array_atom; }

// The group's content and count are measured at every setup, so a restart
// carries only these two.
void HeatFeed::restore(bool started, double discharged) {
  started_ = started;
  discharged_ = discharged;
}

void HeatFeed::post_create() {
  std::vector<std::string> defaults(kFeedColumns, "0");
  defaults[kSeen] = "-1";
  fix_feed_ = fix_->add_property_atom(std::string(fix_->id) + "_feed", true, defaults, true, false);
}

double HeatFeed::heat_content(int i) { return fix_->particles().heat_content(i, T0_); }

// At every setup: the contents of the atoms known, measured anew (a `set`
// between two runs is outside the ledger); at the first, every atom present
// is the initial bed.  Atoms not seen yet after the first setup are charged
// at the next update.
void HeatFeed::setup() {
  double local[2] = {0.0, 0.0}, total[2];
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & fix_->groupbit)) continue;
    if (!started_) {
      feed_[i][kSeen] = static_cast<double>(update->ntimestep);
      feed_[i][kLogged] = 0.0;
    }
    if (feed_[i][kSeen] < 0.0) continue;
    feed_[i][kContent] = heat_content(i);
    local[0] += feed_[i][kContent];
    local[1] += 1.0;
  }
  MPI_Allreduce(local, total, 2, MPI_DOUBLE, MPI_SUM, world);
  content_total_ = total[0];
  count_total_ = total[1];
  started_ = true;
  open_discharge_log();
}

// Before an update: who is gone since the last one (its content then), who
// joined (at the feed temperature).  Booked on rank 0: the ledger's local
// parts are summed over the ranks.
void HeatFeed::before_update(hearth::EnergyLedger &ledger) {
  double local[4] = {0.0, 0.0, 0.0, 0.0}, total[4];
  HeatParticleModel &model = fix_->particles();
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & fix_->groupbit)) continue;
    if (feed_[i][kSeen] >= 0.0) {
      local[0] += feed_[i][kContent];
      local[1] += 1.0;
      continue;
    }
    model.set_temperature(i, o_.T_feed);
    feed_[i][kSeen] = static_cast<double>(update->ntimestep);
    feed_[i][kLogged] = 0.0;
    feed_[i][kContent] = heat_content(i);
    local[2] += feed_[i][kContent];
    local[3] += 1.0;
  }
  MPI_Allreduce(local, total, 4, MPI_DOUBLE, MPI_SUM, world);
  const double gone_n = count_total_ - total[1];
  // none of the known atoms left: nothing left (not a round-off difference)
  const double gone = gone_n > 0.0 ? content_total_ - total[0] : 0.0;
  if (comm->me == 0) {
    typedef hearth::EnergyLedger E;
    ledger.slot[E::CHARGED] += total[2];
    ledger.slot[E::N_CHARGED] += total[3];
    ledger.slot[E::GONE] += gone;
    ledger.slot[E::N_GONE] += gone_n;
    ledger.slot[E::STORED] += total[2] - gone;
  }
}

// After an update: every atom's content, the group's total; the particles
// that fell below the discharge height into the log.
void HeatFeed::after_update() {
  const HeatParticleModel &model = fix_->particles();
  const bool log = !o_.discharge_path.empty();
  std::vector<double> rows;
  double local[3] = {0.0, 0.0, 0.0}, total[3];
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & fix_->groupbit)) continue;
    feed_[i][kContent] = heat_content(i);
    local[0] += feed_[i][kContent];
    local[1] += 1.0;
    if (log && feed_[i][kLogged] == 0.0 && atom->x[i][2] < o_.discharge_z) {
      feed_[i][kLogged] = 1.0;
      const double row[kLogValues] = {static_cast<double>(atom->tag[i]), feed_[i][kSeen],
                                      model.surface_temperature(i), model.mean_temperature(i),
                                      atom->rmass[i]};
      rows.insert(rows.end(), row, row + kLogValues);
      local[2] += 1.0;
    }
  }
  MPI_Allreduce(local, total, 3, MPI_DOUBLE, MPI_SUM, world);
  content_total_ = total[0];
  count_total_ = total[1];
  discharged_ += total[2];
  if (total[2] == 0.0) return;
  // the rows to rank 0, written in tag order of each rank's share
  int mine = static_cast<int>(rows.size());
  std::vector<int> counts(comm->nprocs), offsets(comm->nprocs, 0);
  MPI_Gather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, world);
  std::vector<double> all;
  if (comm->me == 0) {
    for (int r = 1; r < comm->nprocs; r++) offsets[r] = offsets[r - 1] + counts[r - 1];
    all.resize(offsets.back() + counts.back());
  }
  MPI_Gatherv(rows.data(), mine, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE,
              0, world);
  if (comm->me != 0) return;
  const double dt = update->dt;
  const bigint now = update->ntimestep;
  for (size_t k = 0; k < all.size(); k += kLogValues) {
    const double *r = &all[k];
    std::fprintf(discharge_fp_, BIGINT_FORMAT " %.10g %d %.0f %.10g %.15g %.15g %.17g\n", now,
                 now * dt, static_cast<int>(r[0]), r[1], (now - r[1]) * dt, r[2], r[3], r[4]);
  }
  std::fflush(discharge_fp_);
}

// The discharge log (rank 0): new at step 0, else continued, without the
// rows after this run's first step (a resumed run writes them again).
void HeatFeed::open_discharge_log() {
  if (o_.discharge_path.empty() || comm->me != 0 || discharge_fp_) return;
  const bigint now = update->ntimestep;
  std::string kept;
  std::ifstream in(o_.discharge_path.c_str());
  if (now > 0 && in) {
    std::string line;
    while (std::getline(in, line)) {
      if (!line.empty() && line[0] != '#') {
        std::istringstream row(line);
        long long step = 0;
        if (!(row >> step) || step > now) continue;
      }
      kept += line + "\n";
    }
  }
  in.close();
  discharge_fp_ = std::fopen(o_.discharge_path.c_str(), "w");
  if (!discharge_fp_) {
    char msg[512];
    std::snprintf(msg, sizeof(msg), "keyword 'discharge_log': cannot write '%s' (%s)",
                  o_.discharge_path.c_str(), std::strerror(errno));
    error->one(FLERR, msg);
  }
  if (kept.empty())
    std::fprintf(discharge_fp_,
                 "# fix heat/shells %s: each particle once, when its centre first fell below "
                 "z = %g m\n# step time_s tag step_seen residence_s T_surface_K T_mean_K "
                 "mass_kg\n",
                 fix_->id, o_.discharge_z);
  std::fputs(kept.c_str(), discharge_fp_);
  std::fflush(discharge_fp_);
}
