// fix heat/shells keyword `record`: the contacts and states of a window of
// thermal updates, gathered on rank 0 and written in the formats of
// hearth_record.h for hearth-replay.
#ifndef LMP_HEAT_RECORDER_H
#define LMP_HEAT_RECORDER_H

#include <memory>
#include <string>
#include <vector>

#include "hearth_record.h"
#include "lmptype.h"
#include "pointers.h"

namespace LAMMPS_NS {

class FixHeatShells;

// The keywords record PREFIX S E and record_positions N.
struct RecordOptions {
  std::string prefix;
  bigint start, end;  // the window (start, end] of steps; start < 0: no recording
  bigint positions;   // positions at updates whose step is a multiple (0: only at end)
};

class HeatRecorder : protected Pointers {
 public:
  HeatRecorder(FixHeatShells *fix, const RecordOptions &o);
  // at every run's setup: refuses a run that starts inside the window,
  // opens it when the run starts at its first step
  void setup();
  // at the start of an update at step `now`: whether it is recorded
  void begin_update(bigint now);
  bool recording() const { return recording_now_; }
  // the atoms' rotations of this update (cells), NULL when not recording
  std::vector<double> *turns() { return recording_now_ ? &turns_ : NULL; }
  // a contact of this update (only kept while recording): to_contact from
  // the particle's centre towards the contact, ij from particle i towards j;
  // group: the wall's facet group (0: its own curvature)
  void wall_contact(int tag, int wall, double F_n, const double *to_contact, int group);
  void pair_contact(int tag_i, int tag_j, double F_n, const double *ij);
  // after every update (last: the step of the update before)
  void after_update(bigint last);

 private:
  void record(bigint last);
  void gather_frame(hearth::ContactFrame &frame, bool positions);
  // open recordings: the group's particles now (rank 0, tag order) and the
  // frame's joined, gone and logged against those of the update before
  struct Member;
  std::vector<Member> gather_members();
  void membership(const std::vector<Member> &now, hearth::ContactFrame &frame);
  hearth::ShellState gather_state();
  void record_error(const std::string &what) const;
  static void push_direction(std::vector<float> &out, const double *v, double sign);

  FixHeatShells *fix_;
  const RecordOptions o_;
  bool directions_;  // the model records contact directions
  bool open_;        // a fed floor: who joins and leaves is recorded
  // rank 0, open: the particles at the last recorded update in tag order
  std::vector<int32_t> member_tags_, member_logged_;
  std::vector<int64_t> member_seen_;
  bigint recorded_count_ = 0;                 // closed: the group's particles at the window's start
  std::unique_ptr<hearth::BinaryFile> file_;  // rank 0 while recording
  hearth::FrameLayout layout_;                // of the open window's frames
  std::vector<hearth::WallContactEntry> walls_;  // this update, local
  std::vector<uint8_t> wall_groups_;             // with facet groups: per entry of walls_
  std::vector<hearth::PairContactEntry> pairs_;
  // with directions: 3 each, in walls_/pairs_ order; each atom's rotation (tag, then 3)
  std::vector<float> wall_u_, pair_u_;
  std::vector<double> turns_;
  bool recording_now_;
};

}  // namespace LAMMPS_NS

#endif
