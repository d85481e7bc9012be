// fix heat/shells: particles that join the group (charged, e.g. by fix
// insert/rate/region) and leave it (discharged, e.g. deleted by fix
// massflow/mesh ... delete_atoms yes, or lost).  A joining particle starts
// at the feed temperature in every shell; the heat content of the joining
// and the leaving particles enters the ledger (CHARGED, GONE), so that it
// still closes; a particle falling below the discharge height is written
// once to the discharge log, with its residence time and temperatures.
//
// Who left is measured, not told: every atom carries its heat content of the
// last update (property ID_feed, restarted and migrated with it), so the
// content that left is the group's total then minus what the atoms still
// present carried.  Whoever deletes atoms, the ledger sees them go.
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

void FixHeatShells::feed_post_create() {
  feed_id_ = std::string(id) + "_feed";
  std::vector<std::string> defaults(kFeedColumns, "0");
  defaults[kSeen] = "-1";
  fix_feed_ = add_property_atom(feed_id_, true, defaults, true, false);
}

double FixHeatShells::heat_content(int i) {
  const hearth::Material &mat = model_.material[atom->type[i]];
  if (ncells_ == 0)
    return hearth::shell_heat_content(model_.nshells, atom->rmass[i], mat.cp, shells_[i], T0_);
  cells_properties(i);
  return hearth::oriented_energy(oprops_, cellT_[i]) - atom->rmass[i] * mat.cp * T0_;
}

// At every setup: the contents of the atoms known, measured anew (a `set`
// between two runs is outside the ledger); at the first, every atom present
// is the initial bed.  Atoms not seen yet after the first setup are charged
// at the next update.
void FixHeatShells::feed_setup() {
  double local[2] = {0.0, 0.0}, total[2];
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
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
void FixHeatShells::feed_before_update() {
  double local[4] = {0.0, 0.0, 0.0, 0.0}, total[4];
  const int n = model_.nshells, nodes = cell_nodes();
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    if (feed_[i][kSeen] >= 0.0) {
      local[0] += feed_[i][kContent];
      local[1] += 1.0;
      continue;
    }
    for (int k = 0; k < n; k++) shells_[i][k] = T_feed_;
    for (int k = 0; k < nodes; k++) cellT_[i][k] = T_feed_;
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
    ledger_.slot[E::CHARGED] += total[2];
    ledger_.slot[E::N_CHARGED] += total[3];
    ledger_.slot[E::GONE] += gone;
    ledger_.slot[E::N_GONE] += gone_n;
    ledger_.slot[E::STORED] += total[2] - gone;
  }
  ledger_dirty_ = true;
}

// After an update: every atom's content, the group's total; the particles
// that fell below the discharge height into the log.
void FixHeatShells::feed_after_update() {
  const int n = model_.nshells;
  const bool log = !discharge_path_.empty();
  std::vector<double> rows;
  double local[3] = {0.0, 0.0, 0.0}, total[3];
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    feed_[i][kContent] = heat_content(i);
    local[0] += feed_[i][kContent];
    local[1] += 1.0;
    if (log && feed_[i][kLogged] == 0.0 && atom->x[i][2] < discharge_z_) {
      feed_[i][kLogged] = 1.0;
      const double row[kLogValues] = {static_cast<double>(atom->tag[i]), feed_[i][kSeen],
                                      shells_[i][n - 1],
                                      hearth::shell_mean_temperature(n, shells_[i]),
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
  MPI_Gatherv(rows.data(), mine, MPI_DOUBLE, all.data(), counts.data(), offsets.data(),
              MPI_DOUBLE, 0, world);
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
void FixHeatShells::open_discharge_log() {
  if (discharge_path_.empty() || comm->me != 0 || discharge_fp_) return;
  const bigint now = update->ntimestep;
  std::string kept;
  std::ifstream in(discharge_path_.c_str());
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
  discharge_fp_ = std::fopen(discharge_path_.c_str(), "w");
  if (!discharge_fp_) {
    char msg[512];
    std::snprintf(msg, sizeof(msg), "keyword 'discharge_log': cannot write '%s' (%s)",
                  discharge_path_.c_str(), std::strerror(errno));
    error->one(FLERR, msg);
  }
  if (kept.empty())
    std::fprintf(discharge_fp_,
                 "# fix heat/shells %s: each particle once, when its centre first fell below "
                 "z = %g m\n# step time_s tag step_seen residence_s T_surface_K T_mean_K "
                 "mass_kg\n",
                 id, discharge_z_);
  std::fputs(kept.c_str(), discharge_fp_);
  std::fflush(discharge_fp_);
}

FixHeatShells::Turnover FixHeatShells::turnover() {
  const std::vector<double> &total = ledger_totals();
  const int nwall = static_cast<int>(walls_.size());
  typedef hearth::EnergyLedger E;
  Turnover t = {total[nwall + E::N_CHARGED], total[nwall + E::N_GONE], discharged_};
  return t;
}
