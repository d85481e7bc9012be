// fix heat/shells: particles that join the group (charged, e.g. by fix
// insert/rate/region) and leave it (discharged, e.g. deleted by fix
// massflow/mesh ... delete_atoms yes, or lost): keywords feed_temperature
// and discharge_log.  A joining particle starts at the feed temperature in
// every shell and cell; the heat content of the joining and the leaving
// particles enters the ledger (CHARGED, GONE), so that it still closes; a
// particle falling below the discharge height is written once to the
// discharge log, with its residence time and temperatures.
//
// Who left is measured, not told: every atom carries its heat content of the
// last update (property ID_feed, restarted and migrated with it), so the
// content that left is the group's total then minus what the atoms still
// present carried.  Whoever deletes atoms, the ledger sees them go.
#ifndef LMP_HEAT_FEED_H
#define LMP_HEAT_FEED_H

#include <cstdio>
#include <string>

#include "hearth_thermal_step.h"
#include "pointers.h"

namespace LAMMPS_NS {

class FixHeatShells;

// The keywords feed_temperature T and discharge_log FILE Z.
struct FeedOptions {
  double T_feed;               // [K] of a particle that joins
  std::string discharge_path;  // empty: no log
  double discharge_z;          // [m] a particle below it is written to the log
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
  // restart: whether the initial bed is known, the particles logged
  bool started() const { return started_; }
  void restore(bool started, double discharged);

 private:
  void open_discharge_log();
  double heat_content(int i);

  FixHeatShells *fix_;
  const FeedOptions o_;
  const double T0_;     // the ledger's reference temperature [K]
  FILE *discharge_fp_;  // rank 0
  class FixPropertyAtom *fix_feed_;
  double **feed_;
  bool started_;          // the initial bed is known (at the first setup)
  double content_total_;  // the group's heat content after the last update [J]
  double count_total_;    // the group's particles then
  double discharged_;     // particles written to the discharge log
};

}  // namespace LAMMPS_NS

#endif
