// fix heat/shells: particles that join the group (charged, e.g. by fix
// insert/rate/region) and leave it (discharged, e.g. deleted by fix
// massflow/mesh ... delete_atoms yes, or lost): keywords feed_temperature,
// feed_stream and discharge_log.  A joining particle starts at the feed
// temperature in every shell and cell, or (feed_stream) with the whole
// thermal state of the next particle of another floor's discharge log, in
// the order that floor discharged them; the heat content of the joining and
// the leaving particles enters the ledger (CHARGED, GONE), so that it still
// closes; a particle falling below the discharge height is written once to
// the discharge log, with its residence time, temperatures and whole
// thermal state; a joining one (join_log) once to the join log, with the
// stream's row it took, which follows a particle from floor to floor.
//
// Who left is measured, not told: every atom carries its heat content of the
// last update (property ID_feed, restarted and migrated with it), so the
// content that left is the group's total then minus what the atoms still
// present carried.  Whoever deletes atoms, the ledger sees them go.
#ifndef LMP_HEAT_FEED_H
#define LMP_HEAT_FEED_H

#include <cstdio>
#include <string>
#include <vector>

#include "hearth_discharge_log.h"
#include "hearth_thermal_step.h"
#include "pointers.h"

namespace LAMMPS_NS {

class FixHeatShells;

// The keywords feed_temperature T, feed_stream FILE, discharge_log FILE Z
// and join_log FILE.
struct FeedOptions {
  double T_feed;               // [K] of a particle that joins
  std::string stream_path;     // another floor's discharge log: the joining particles' states
  std::string discharge_path;  // empty: no log
  std::string join_path;       // empty: no join log
  double discharge_z;          // [m] a particle below it is written to the log
  bool given = false;          // a feed keyword given: a fed floor (particles join and leave)
};

class HeatFeed : protected Pointers {
 public:
  HeatFeed(FixHeatShells *fix, const FeedOptions &o, double T0);
  ~HeatFeed();
  void post_create();
  void update_pointers();
  // at every setup: the contents measured anew; at the first the bed is initial
  void setup();
  // before an update (who left, who joined) and after it (contents, the log)
  void before_update(hearth::EnergyLedger &ledger);
  void after_update();
  double discharged() const { return discharged_; }
  // keyword record: whether this is a fed floor, the feed temperature (< 0:
  // a stream), the ledger's reference; atom i's step seen (-1: joining at
  // the next update) and whether it is in the discharge log
  bool fed() const { return o_.given; }
  double feed_temperature() const { return o_.stream_path.empty() ? o_.T_feed : -1.0; }
  double reference_temperature() const { return T0_; }
  long long seen(int i) const;
  bool logged(int i) const;
  // restart: whether the initial bed is known, the particles logged, the
  // stream's rows taken
  bool started() const { return started_; }
  long stream_taken() const { return stream_taken_; }
  void restore(bool started, double discharged, long stream_taken);

 private:
  FILE *reopen_log(const std::string &path, const char *keyword, bool &continued);
  void open_discharge_log();
  void open_join_log();
  void read_stream();
  std::vector<int> joining_tags(const std::vector<int> &joining);
  void charge_from_stream(const std::vector<int> &joining, const std::vector<int> &tags);
  double heat_content(int i);

  FixHeatShells *fix_;
  const FeedOptions o_;
  const double T0_;     // the ledger's reference temperature [K]
  FILE *discharge_fp_;  // rank 0
  FILE *join_fp_;       // rank 0
  class FixPropertyAtom *fix_feed_;
  double **feed_;
  bool started_;                              // the initial bed is known (at the first setup)
  double content_total_;                      // the group's heat content after the last update [J]
  double count_total_;                        // the group's particles then
  double discharged_;                         // particles written to the discharge log
  std::vector<hearth::DischargeRow> stream_;  // feed_stream's rows, in the order of discharge
  bool stream_read_;
  long stream_taken_;  // rows given to joining particles so far
};

}  // namespace LAMMPS_NS

#endif
