// fix heat/shells: particles that join and leave the group (heat_feed.h).
#include "heat_feed.h"

#include <algorithm>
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
#include "hearth_discharge_log.h"
#include "heat_particle_model.h"
#include "update.h"

using namespace LAMMPS_NS;

namespace {
// Columns of the property ID_feed: the step of the first update that saw the
// atom (-1: not yet), its heat content at the last update relative to the
// initial temperature [J], and 1 once it is in the discharge log.
const int kSeen = 0, kContent = 1, kLogged = 2, kFeedColumns = 3;
// Values per discharge-log row gathered to rank 0 before the thermal state:
// tag, step seen, surface and mean temperature, mass, radius, type.
const int kLogValues = 7;
}  // namespace

HeatFeed::HeatFeed(FixHeatShells *fix, const FeedOptions &o, double T0)
    : Pointers(fix->lammps()),
      fix_(fix),
      o_(o),
      T0_(T0),
      discharge_fp_(NULL),
      join_fp_(NULL),
      fix_feed_(NULL),
      feed_(NULL),
      started_(false),
      content_total_(0.0),
      count_total_(0.0),
      discharged_(0.0),
      stream_read_(false),
      stream_taken_(0) {}

HeatFeed::~HeatFeed() {
  if (discharge_fp_) std::fclose(discharge_fp_);
  if (join_fp_) std::fclose(join_fp_);
}

void HeatFeed::update_pointers() { feed_ = fix_feed_->array_atom; }

// The group's content and count are measured at every setup, so a restart
// carries only these two.
void HeatFeed::restore(bool started, double discharged, long stream_taken) {
  started_ = started;
  discharged_ = discharged;
  stream_taken_ = stream_taken;
}

void HeatFeed::post_create() {
  std::vector<std::string> defaults(kFeedColumns, "0");
  defaults[kSeen] = "-1";
  fix_feed_ = fix_->add_property_atom(std::string(fix_->id) + "_feed", true, defaults, true, false);
}

long long HeatFeed::seen(int i) const { return static_cast<long long>(feed_[i][kSeen]); }
bool HeatFeed::logged(int i) const { return feed_[i][kLogged] != 0.0; }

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
  open_join_log();
  if (!o_.stream_path.empty() && !stream_read_) read_stream();
}

// feed_stream: rank 0 reads the whole log (a floor's discharge, small beside
// the particles' dumps) and every rank parses the same text, so all stop
// alike on a bad row.  A particle written twice (its floor resumed from
// before its discharge) counts once, as last written; rows in the order of
// (step, tag), whatever the rank count of the floor that wrote them.
void HeatFeed::read_stream() {
  char msg[640];
  std::string text;
  int state[2] = {0, 0};  // readable, errno
  if (comm->me == 0) {
    std::ifstream in(o_.stream_path.c_str());
    if (in) {
      std::ostringstream all;
      all << in.rdbuf();
      text = all.str();
      state[0] = 1;
    } else {
      state[1] = errno;
    }
  }
  MPI_Bcast(state, 2, MPI_INT, 0, world);
  if (!state[0]) {
    std::snprintf(msg, sizeof(msg), "keyword 'feed_stream': cannot read '%s' (%s)",
                  o_.stream_path.c_str(), std::strerror(state[1]));
    error->all(FLERR, msg);
  }
  long length = static_cast<long>(text.size());
  MPI_Bcast(&length, 1, MPI_LONG, 0, world);
  text.resize(length);
  MPI_Bcast(&text[0], static_cast<int>(length), MPI_CHAR, 0, world);
  const int bad = hearth::parse_discharge_log(text, stream_);
  if (bad)
    error->all(FLERR,
               hearth::discharge_row_error("keyword 'feed_stream'", o_.stream_path, bad).c_str());
  stream_read_ = true;
}

// The tags of the particles joining at this update over all ranks, sorted.
std::vector<int> HeatFeed::joining_tags(const std::vector<int> &joining) {
  int mine = static_cast<int>(joining.size());
  std::vector<int> counts(comm->nprocs), offsets(comm->nprocs, 0), tags;
  MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, world);
  for (int r = 1; r < comm->nprocs; r++) offsets[r] = offsets[r - 1] + counts[r - 1];
  const int n = offsets.back() + counts.back();
  if (n == 0) return tags;
  std::vector<int> local_tags(mine);
  for (int k = 0; k < mine; k++) local_tags[k] = atom->tag[joining[k]];
  tags.resize(n);
  MPI_Allgatherv(local_tags.data(), mine, MPI_INT, tags.data(), counts.data(), offsets.data(),
                 MPI_INT, world);
  std::sort(tags.begin(), tags.end());
  return tags;
}

// The particles joining at this update take the stream's next rows, in
// the order of their tags over all ranks (so 1 and N ranks agree).
void HeatFeed::charge_from_stream(const std::vector<int> &joining, const std::vector<int> &tags) {
  const int mine = static_cast<int>(joining.size());
  const int n = static_cast<int>(tags.size());
  if (n == 0) return;
  char msg[640];
  if (stream_taken_ + n > static_cast<long>(stream_.size())) {
    std::snprintf(msg, sizeof(msg),
                  "keyword 'feed_stream': '%s' holds %ld particle(s); %ld were taken and %d "
                  "more join now (step " BIGINT_FORMAT "): the stream ran out",
                  o_.stream_path.c_str(), static_cast<long>(stream_.size()), stream_taken_, n,
                  update->ntimestep);
    error->all(FLERR, msg);
  }
  HeatParticleModel &model = fix_->particles();
  const int size = model.state_size();
  for (int k = 0; k < mine; k++) {
    const int i = joining[k];
    const long pos = std::lower_bound(tags.begin(), tags.end(), atom->tag[i]) - tags.begin();
    const hearth::DischargeRow &r = stream_[stream_taken_ + pos];
    const char *what = NULL;
    if (static_cast<int>(r.state.size()) != size)
      what = "a thermal state of another size (shells, cells)";
    else if (r.type != atom->type[i])
      what = "another atom type";
    else if (std::fabs(r.radius - atom->radius[i]) > 1e-9 * atom->radius[i])
      what = "another radius";
    if (what) {
      std::snprintf(msg, sizeof(msg),
                    "keyword 'feed_stream': particle %d of '%s' (tag %d there: type %d, radius "
                    "%.9g m, %d values) has %s than the particle joining here (tag %d: type %d, "
                    "radius %.9g m, %d values)",
                    static_cast<int>(stream_taken_ + pos + 1), o_.stream_path.c_str(), r.tag,
                    r.type, r.radius, static_cast<int>(r.state.size()), what, atom->tag[i],
                    atom->type[i], atom->radius[i], size);
      error->one(FLERR, msg);
    }
    model.set_thermal_state(i, r.state.data());
  }
  stream_taken_ += n;
}

// Before an update: who is gone since the last one (its content then), who
// joined (at the feed temperature).  Booked on rank 0: the ledger's local
// parts are summed over the ranks.
void HeatFeed::before_update(hearth::EnergyLedger &ledger) {
  double local[4] = {0.0, 0.0, 0.0, 0.0}, total[4];
  HeatParticleModel &model = fix_->particles();
  std::vector<int> joining;
  for (int i = 0; i < atom->nlocal; i++)
    if ((atom->mask[i] & fix_->groupbit) && feed_[i][kSeen] < 0.0) joining.push_back(i);
  const bool streamed = !o_.stream_path.empty();
  if (streamed || !o_.join_path.empty()) {
    const std::vector<int> tags = joining_tags(joining);
    const long first_row = stream_taken_ + 1;  // the rows the stream gives now start here
    if (streamed) charge_from_stream(joining, tags);
    if (join_fp_ && !tags.empty()) {  // once they are charged
      for (size_t k = 0; k < tags.size(); k++)
        std::fprintf(join_fp_, BIGINT_FORMAT " %d %ld\n", update->ntimestep, tags[k],
                     streamed ? first_row + static_cast<long>(k) : 0L);
      std::fflush(join_fp_);
    }
  }
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & fix_->groupbit)) continue;
    if (feed_[i][kSeen] >= 0.0) {
      local[0] += feed_[i][kContent];
      local[1] += 1.0;
      continue;
    }
    if (o_.stream_path.empty()) model.set_temperature(i, o_.T_feed);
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
  const int size = model.state_size(), per_row = kLogValues + size;
  std::vector<double> rows, state(size);
  double local[3] = {0.0, 0.0, 0.0}, total[3];
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & fix_->groupbit)) continue;
    feed_[i][kContent] = heat_content(i);
    local[0] += feed_[i][kContent];
    local[1] += 1.0;
    if (log && feed_[i][kLogged] == 0.0 && atom->x[i][2] < o_.discharge_z) {
      feed_[i][kLogged] = 1.0;
      const double row[kLogValues] = {
          static_cast<double>(atom->tag[i]), feed_[i][kSeen], model.surface_temperature(i),
          model.mean_temperature(i),         atom->rmass[i],  atom->radius[i],
          static_cast<double>(atom->type[i])};
      rows.insert(rows.end(), row, row + kLogValues);
      model.thermal_state(i, state.data());
      rows.insert(rows.end(), state.begin(), state.end());
      local[2] += 1.0;
    }
  }
  MPI_Allreduce(local, total, 3, MPI_DOUBLE, MPI_SUM, world);
  content_total_ = total[0];
  count_total_ = total[1];
  discharged_ += total[2];
  if (total[2] == 0.0) return;
  // the rows to rank 0, written rank by rank (a stream sorts them by tag)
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
  for (size_t k = 0; k < all.size(); k += per_row) {
    const double *r = &all[k];
    hearth::write_discharge_row(discharge_fp_, now, dt, static_cast<int>(r[0]),
                                static_cast<long long>(r[1]), r[2], r[3], r[4], r[5],
                                static_cast<int>(r[6]), r + kLogValues, size);
  }
  std::fflush(discharge_fp_);
}

// A log of rank 0 (discharge_log, join_log): new at step 0, else continued
// without its rows after this run's first step (a resumed run writes them
// again); `continued`: it held rows of an earlier run (no header due).
FILE *HeatFeed::reopen_log(const std::string &path, const char *keyword, bool &continued) {
  const bigint now = update->ntimestep;
  std::string kept;
  std::ifstream in(path.c_str());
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
  FILE *fp = std::fopen(path.c_str(), "w");
  if (!fp) {
    char msg[512];
    std::snprintf(msg, sizeof(msg), "keyword '%s': cannot write '%s' (%s)", keyword, path.c_str(),
                  std::strerror(errno));
    error->one(FLERR, msg);
  }
  std::fputs(kept.c_str(), fp);
  continued = !kept.empty();
  return fp;
}

void HeatFeed::open_discharge_log() {
  if (o_.discharge_path.empty() || comm->me != 0 || discharge_fp_) return;
  bool continued = false;
  discharge_fp_ = reopen_log(o_.discharge_path, "discharge_log", continued);
  if (!continued)
    hearth::write_discharge_log_header(
        discharge_fp_, ("fix heat/shells " + std::string(fix_->id)).c_str(), o_.discharge_z);
  std::fflush(discharge_fp_);
}

// The join log (rank 0): each joining particle once, its step, tag and the
// feed stream's row it took (1-based in the stream's order; 0: at the feed
// temperature), as hearth-replay --join-log writes it.
void HeatFeed::open_join_log() {
  if (o_.join_path.empty() || comm->me != 0 || join_fp_) return;
  bool continued = false;
  join_fp_ = reopen_log(o_.join_path, "join_log", continued);
  if (!continued)
    std::fprintf(join_fp_,
                 "# fix heat/shells %s: each joining particle once\n"
                 "# step tag stream_row (the row of %s it took, 1-based in its order (step, "
                 "tag); 0: at the feed temperature)\n",
                 fix_->id, o_.stream_path.empty() ? "the feed stream" : o_.stream_path.c_str());
  std::fflush(join_fp_);
}
