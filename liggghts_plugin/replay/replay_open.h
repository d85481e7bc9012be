// hearth-replay of a fed floor (an open recording, hearth_record.h): the
// particles join and leave.  Every particle history of the recordings is a
// slot; a replayed particle occupies a slot from the update it joins (at the
// feed temperature, or with the next state of a feed stream) to the one it
// is gone before, and is written to the discharge log where its slot was.
// The recordings are played as recorded to the end of the cycle, the
// longest stretch of the last recording (the window) between two of its
// updates with positions that hold alike particles; then the cycle
// repeats: at its end the particles present move to the slots present at
// its start, the nearest in place (least total squared distance, those in
// the discharge log already to those that were), so each continues along a
// trajectory that starts where it ends.
#ifndef HEARTH_REPLAY_OPEN_H
#define HEARTH_REPLAY_OPEN_H

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "hearth_assignment.h"
#include "hearth_bed_step.h"
#include "hearth_discharge_log.h"
#include "hearth_model_state.h"
#include "hearth_outputs.h"
#include "hearth_record.h"
#include "hearth_thermal_step.h"
#include "replay_checkpoint.h"
#include "replay_contacts.h"
#include "replay_dump.h"
#include "replay_options.h"

namespace hearth_replay {

using hearth::RecordError;

// Whether the recording at `path` is a fed floor's (open).
inline bool is_open_recording(const std::string &path) {
  hearth::BinaryFile f(path, "rb");
  return hearth::read_contacts_header(f).open;
}

// Consecutive open recordings as slots: per frame who joins, who is gone,
// who is logged and who is present (slots, the last in tag order), each
// contact's slots.
struct OpenWindow {
  hearth::ContactsHeader header;  // the first recording's
  std::vector<hearth::ContactFrame> frames;
  std::vector<long long> prev_step;  // per frame: the step its update starts at
  std::vector<hearth::RecordedParticle> slots;
  std::vector<std::vector<int>> joined, left, logged, present;
  std::vector<std::vector<int>> wall_slot, pair_slots;  // per contact; pairs: 2 each
  std::vector<int> initial;  // present at the first recording's start (tag order)
  size_t window_begin = 0;   // the last recording's first frame
  // the cycle: frames [cycle_begin, end), after step `start`; npos: none
  // (no update of the window holds as many particles as its end)
  size_t cycle_begin = npos;
  long long start = 0;
  std::vector<int> start_present;              // the slots present then (tag order)
  std::vector<double> start_x;                 // and their positions
  std::vector<char> start_logged, end_logged;  // logged then, at the end
  long long window_steps = 0;                  // the last recording's length [steps], all of it
  static const size_t npos = static_cast<size_t>(-1);
  bool cycles() const { return cycle_begin != npos; }
  long long cycle_length() const { return cycles() ? frames.back().step - start : 0; }
};

// Reads the recordings `paths` (consecutive, the last the window) of one
// fed floor; `initial_logged`: the start state's logged flags (tag order).
// cycle_from >= 0: the cycle starts at or after that step (in the window),
// else at the window's start or after.
inline OpenWindow read_open_window(const std::vector<std::string> &paths,
                                   const std::vector<int32_t> &initial_logged,
                                   long long cycle_from = -1,
                                   long long until = std::numeric_limits<long long>::max(),
                                   long long period = 0) {
  OpenWindow w;
  std::map<int32_t, int> slot_of;               // the particles present now, by tag
  std::vector<char> logged;                     // per slot: in the discharge log
  std::vector<std::vector<char>> logged_after;  // per frame of the window: `logged` after it
  std::vector<int> window_start;  // the window's start: its slots, positions, logged flags
  std::vector<double> window_x0;
  std::vector<char> window_logged;
  long long window_step = 0;
  for (size_t k = 0; k < paths.size(); k++) {
    hearth::BinaryFile f(paths[k], "rb");
    const hearth::ContactsHeader h = hearth::read_contacts_header(f);
    if (!h.open)
      throw RecordError(paths[k] + ": not a fed floor's recording (no particles join or leave); " +
                        "it cannot follow " + paths[0]);
    if (k == 0) {
      w.header = h;
      for (size_t i = 0; i < h.particles.size(); i++) {
        slot_of[h.particles[i].tag] = static_cast<int>(w.slots.size());
        w.initial.push_back(static_cast<int>(w.slots.size()));
        w.slots.push_back(h.particles[i]);
        logged.push_back(initial_logged.size() == h.particles.size() ? initial_logged[i] : 0);
      }
    } else {
      if (!h.same_model(w.header))
        throw RecordError(paths[k] + ": recorded with another model than " + paths[0]);
      const long long before = w.frames.back().step;
      if (h.window_start_step != before)
        throw RecordError(paths[k] + ": starts at step " + std::to_string(h.window_start_step) +
                          ", the recording before ends at " + std::to_string(before));
      bool same = h.particles.size() == slot_of.size();
      size_t i = 0;
      for (std::map<int32_t, int>::const_iterator it = slot_of.begin(); same && it != slot_of.end();
           ++it, ++i)
        same = it->first == h.particles[i].tag;
      if (!same)
        throw RecordError(paths[k] +
                          ": starts with other particles than the recording before "
                          "ends with");
    }
    if (k + 1 == paths.size()) {  // the window: the cycle may start at its start
      w.window_begin = w.frames.size();
      window_x0 = h.x0;
      for (std::map<int32_t, int>::const_iterator it = slot_of.begin(); it != slot_of.end(); ++it)
        window_start.push_back(it->second);
      window_logged = logged;
      window_step = h.window_start_step;
    }
    hearth::ContactFrame fr;
    size_t natoms = h.particles.size();
    long long prev = h.window_start_step;
    const hearth::FrameLayout layout(h);
    const size_t first = w.frames.size();
    while (hearth::read_frame(f, natoms, layout, fr)) {
      if (fr.step <= prev) throw RecordError(paths[k] + ": frames out of order");
      const auto slot = [&](int32_t tag) {
        std::map<int32_t, int>::const_iterator it = slot_of.find(tag);
        if (it == slot_of.end())
          throw RecordError(paths[k] + ": frame at step " + std::to_string(fr.step) +
                            " names particle " + std::to_string(tag) + ", which is not present");
        return it->second;
      };
      std::vector<int> left, joined, logs, present, walls, pairs;
      for (size_t j = 0; j < fr.left.size(); j++) {
        left.push_back(slot(fr.left[j]));
        slot_of.erase(fr.left[j]);
      }
      for (size_t j = 0; j < fr.joined.size(); j++) {
        if (slot_of.count(fr.joined[j].tag))
          throw RecordError(paths[k] + ": particle " + std::to_string(fr.joined[j].tag) +
                            " joins at step " + std::to_string(fr.step) + " while present");
        slot_of[fr.joined[j].tag] = static_cast<int>(w.slots.size());
        joined.push_back(static_cast<int>(w.slots.size()));
        w.slots.push_back(fr.joined[j]);
        logged.push_back(0);
      }
      for (size_t j = 0; j < fr.logged.size(); j++) {
        logs.push_back(slot(fr.logged[j]));
        logged[logs.back()] = 1;
      }
      for (std::map<int32_t, int>::const_iterator it = slot_of.begin(); it != slot_of.end(); ++it)
        present.push_back(it->second);
      if (present.size() != natoms) throw RecordError(paths[k] + ": corrupt frame (membership)");
      for (size_t j = 0; j < fr.walls.size(); j++) walls.push_back(slot(fr.walls[j].tag));
      for (size_t j = 0; j < fr.pairs.size(); j++) {
        pairs.push_back(slot(fr.pairs[j].tag_i));
        pairs.push_back(slot(fr.pairs[j].tag_j));
      }
      w.prev_step.push_back(prev);
      prev = fr.step;
      w.frames.push_back(fr);
      w.left.push_back(left);
      w.joined.push_back(joined);
      w.logged.push_back(logs);
      w.present.push_back(present);
      w.wall_slot.push_back(walls);
      w.pair_slots.push_back(pairs);
      if (k + 1 == paths.size() && (!fr.x.empty() || present.empty()))
        logged_after.push_back(logged);
      else if (k + 1 == paths.size())
        logged_after.push_back(std::vector<char>());
    }
    if (w.frames.size() == first) throw RecordError(paths[k] + ": no frames (empty window)");
  }
  // an update's positions (none needed where none is present)
  const auto placed = [&w](size_t f) { return !w.frames[f].x.empty() || w.present[f].empty(); };
  if (!placed(w.frames.size() - 1))
    throw RecordError(paths.back() + ": the last frame has no positions (window not closed?)");
  // The cycle: the longest stretch of the window between two of its updates
  // with positions (the start may be the window's start) that hold the same
  // particles: as many of each kind (type, radius), as many of them in the
  // discharge log already; with a period (the arm's revolution [steps]) a
  // whole number of periods long, so that the arm is back where it was.  The recordings are played
  // to its end, then it is cycled; the frames after its end are left out.
  if (cycle_from >= 0 && !(cycle_from >= window_step && cycle_from < w.frames.back().step))
    throw RecordError("--cycle-from " + std::to_string(cycle_from) +
                      ": not inside the window's steps [" + std::to_string(window_step) + ", " +
                      std::to_string(w.frames.back().step) + ")");
  w.window_steps = w.frames.back().step - window_step;
  typedef std::vector<std::pair<std::pair<int, double>, int>> Kinds;
  const auto kinds = [&w](const std::vector<int> &slots, const std::vector<char> &flags) {
    Kinds k;
    for (size_t j = 0; j < slots.size(); j++)
      k.push_back(std::make_pair(std::make_pair(w.slots[slots[j]].type, w.slots[slots[j]].radius),
                                 flags[slots[j]]));
    std::sort(k.begin(), k.end());
    return k;
  };
  if (until <= w.frames.back().step) {  // no cycle needed: the recordings as recorded
    for (size_t j = 0; j < w.present.back().size(); j++)
      w.end_logged.push_back(logged[w.present.back()[j]]);
    return w;
  }
  // per kinds (and, with a period, the phase of the step in it): the
  // earliest start (-1: the window's start) and the latest end
  const long long none = -2;
  typedef std::pair<Kinds, long long> Key;
  const auto phase = [period](long long step) { return period > 0 ? step % period : 0; };
  std::map<Key, std::pair<long long, long long>> span;
  const size_t window_frames = w.frames.size() - w.window_begin;
  for (long long c = -1; c < static_cast<long long>(window_frames); c++) {
    const size_t f = w.window_begin + static_cast<size_t>(c);
    if (c >= 0 && !placed(f)) continue;
    const Kinds k = c < 0 ? kinds(window_start, window_logged)
                          : kinds(w.present[f], logged_after[static_cast<size_t>(c)]);
    const long long step = c < 0 ? window_step : w.frames[f].step;
    std::pair<long long, long long> &se =
        span.insert(std::make_pair(Key(k, phase(step)), std::make_pair(none, none))).first->second;
    if (se.first == none && step >= cycle_from) se.first = c;
    if (c >= 0) se.second = c;
  }
  long long best_start = none, best_end = none, best = 0;
  const auto length = [&](long long s0, long long e) {
    return w.frames[w.window_begin + e].step -
           (s0 < 0 ? window_step : w.frames[w.window_begin + static_cast<size_t>(s0)].step);
  };
  for (std::map<Key, std::pair<long long, long long>>::const_iterator it = span.begin();
       it != span.end(); ++it) {
    const long long s0 = it->second.first, e = it->second.second;
    if (s0 == none || e == none || e <= s0) continue;
    if (length(s0, e) > best || (length(s0, e) == best && e > best_end)) {
      best = length(s0, e);
      best_start = s0;
      best_end = e;
    }
  }
  // the recordings' own end where its cycle is nearly as long: all of the
  // coupled run is played
  const long long last = static_cast<long long>(window_frames) - 1;
  const std::pair<long long, long long> &at_end =
      span[Key(kinds(w.present.back(), logged_after[static_cast<size_t>(last)]),
               phase(w.frames.back().step))];
  if (at_end.first != none && at_end.first < last && 4 * length(at_end.first, last) >= 3 * best) {
    best_start = at_end.first;
    best_end = last;
  }
  if (best_end == none) {  // no cycle: the recordings end where no earlier update is alike
    for (size_t j = 0; j < w.present.back().size(); j++)
      w.end_logged.push_back(logged[w.present.back()[j]]);
    return w;
  }
  const size_t keep = w.window_begin + static_cast<size_t>(best_end) + 1;
  w.frames.resize(keep);
  w.prev_step.resize(keep);
  w.left.resize(keep);
  w.joined.resize(keep);
  w.logged.resize(keep);
  w.present.resize(keep);
  w.wall_slot.resize(keep);
  w.pair_slots.resize(keep);
  if (best_start < 0) {
    w.cycle_begin = w.window_begin;
    w.start = window_step;
    w.start_present = window_start;
    w.start_x = window_x0;
    for (size_t j = 0; j < window_start.size(); j++)
      w.start_logged.push_back(window_logged[window_start[j]]);
  } else {
    const size_t f = w.window_begin + static_cast<size_t>(best_start);
    w.cycle_begin = f + 1;
    w.start = w.frames[f].step;
    w.start_present = w.present[f];
    w.start_x = w.frames[f].x;
    const std::vector<char> &flags = logged_after[static_cast<size_t>(best_start)];
    for (size_t j = 0; j < w.present[f].size(); j++)
      w.start_logged.push_back(flags[w.present[f][j]]);
  }
  const std::vector<char> &end_flags = logged_after[static_cast<size_t>(best_end)];
  for (size_t j = 0; j < w.present.back().size(); j++)
    w.end_logged.push_back(end_flags[w.present.back()[j]]);
  return w;
}

// The replayed particles of a fed floor, slot by slot.
class OpenReplay {
 public:
  // Every joining particle from now on gets a row in fp: its step, its
  // tag (the discharge log's: with the step, who it is) and the feed
  // stream's row it took, 1-based in the stream's order (0: at T_feed).
  // A particle is followed from floor to floor by it.
  void set_join_log(FILE *fp) { joins_ = fp; }

  // The feed: every joining particle at T_feed [K], or (stream non-empty)
  // with the next state of another floor's discharge log.
  OpenReplay(const OpenWindow &w, const hearth::ThermalModel &model, const hearth::ShellState &s,
             double T_feed, const std::vector<hearth::DischargeRow> &stream,
             const std::string &stream_path)
      : w_(w),
        m_(model),
        n_(model.nshells),
        nwall_(static_cast<int>(model.walls.size())),
        ledger_(nwall_),
        T_feed_(T_feed),
        stream_(stream),
        stream_path_(stream_path),
        radial_(m_, s) {
    const size_t S = w.slots.size();
    if (!s.open) throw RecordError("the state is not a fed floor's (record it with this build)");
    if (s.nshells != n_ || s.nwall != nwall_ || s.nodes != 0)
      throw RecordError("the state does not belong to this recording (shells, walls or cells)");
    if (s.tags.size() != w.initial.size())
      throw RecordError("the state holds " + std::to_string(s.tags.size()) +
                        " particles, the recording starts with " +
                        std::to_string(w.initial.size()));
    for (size_t i = 0; i < s.tags.size(); i++)
      if (w.slots[w.initial[i]].tag != s.tags[i])
        throw RecordError("state and recording hold different particles (tag " +
                          std::to_string(s.tags[i]) + ")");
    if (s.step != w.header.window_start_step)
      throw RecordError("the state is of step " + std::to_string(s.step) +
                        ", the recordings start at " + std::to_string(w.header.window_start_step));
    T_.assign(S * n_, 0.0);
    id_.assign(S, -1);
    seen_.assign(S, -1);
    logged_.assign(S, 0);
    content_.assign(S, 0.0);
    flows_.assign(S * hearth::flow_columns(nwall_), 0.0);
    ledger_.assign(s.ledger.data(), nwall_);
    step_ = s.step;
    bed_.resize(S);
    for (size_t i = 0; i < S; i++) {
      const hearth::RecordedParticle &p = w.slots[i];
      hearth::BedParticle b = {p.type,
                               p.radius,
                               p.mass,
                               &T_[i * n_],
                               NULL,
                               NULL,
                               &flows_[i * hearth::flow_columns(nwall_)]};
      bed_[i] = b;
    }
    int32_t max_tag = 0;
    for (size_t i = 0; i < S; i++) max_tag = std::max(max_tag, w.slots[i].tag);
    next_id_ = max_tag + 1;
    for (size_t i = 0; i < s.tags.size(); i++) {
      const int k = w.initial[i];
      std::copy(&s.T[i * n_], &s.T[i * n_] + n_, &T_[k * n_]);
      id_[k] = s.tags[i];
      seen_[k] = s.seen[i];
      logged_[k] = s.logged[i] != 0;
      content_[k] = content(k);
    }
    // the conductance of every recorded contact, once
    wall_h_.resize(w.frames.size());
    pair_h_.resize(w.frames.size());
    for (size_t f = 0; f < w.frames.size(); f++)
      frame_conductances(
          m_, w.frames[f],
          [&](size_t k) -> const hearth::RecordedParticle & { return w.slots[w.wall_slot[f][k]]; },
          [&](size_t k, const hearth::RecordedParticle *&a, const hearth::RecordedParticle *&b) {
            a = &w.slots[w.pair_slots[f][2 * k]];
            b = &w.slots[w.pair_slots[f][2 * k + 1]];
          },
          wall_h_[f], pair_h_[f]);
    next_ = 0;
  }

  long long step() const { return step_; }
  const hearth::EnergyLedger &ledger() const { return ledger_; }
  // whether the frame played last has positions
  bool positions_now() const { return last_ && (!last_->x.empty() || last_present_->empty()); }
  size_t present() const { return last_present_ ? last_present_->size() : w_.initial.size(); }
  long long cycles() const { return cycles_; }

  // One recorded update; the discharge log rows of those logged after it to `log`.
  long long advance(FILE *log) {
    if (next_ == w_.frames.size()) wrap();
    const size_t f = next_;
    const hearth::ContactFrame &fr = w_.frames[f];
    const long long step_new = step_ + (fr.step - w_.prev_step[f]);
    typedef hearth::EnergyLedger E;
    for (size_t j = 0; j < w_.left[f].size(); j++) {  // gone since the update before
      const int k = w_.left[f][j];
      ledger_.slot[E::GONE] += content_[k];
      ledger_.slot[E::STORED] -= content_[k];
      ledger_.slot[E::N_GONE] += 1.0;
      id_[k] = -1;
    }
    for (size_t j = 0; j < w_.joined[f].size(); j++) join(w_.joined[f][j], step_new);
    const std::vector<int> &members = w_.present[f];
    contacts_.clear();
    if (m_.particle_particle)
      for (size_t k = 0; k < fr.pairs.size(); k++) {
        hearth::BedPair p = {w_.pair_slots[f][2 * k],
                             w_.pair_slots[f][2 * k + 1],
                             true,
                             pair_h_[f][k],
                             {0.0, 0.0, 0.0}};
        contacts_.pairs.push_back(p);
      }
    for (size_t e = 0; e < fr.walls.size(); e++) {
      const int group = fr.wall_group.empty() ? 0 : fr.wall_group[e];
      hearth::BedWallContact c = {
          w_.wall_slot[f][e], fr.walls[e].wall, wall_h_[f][e], {0.0, 0.0, 0.0}, group};
      contacts_.walls.push_back(c);
    }
    // the loss term over the particles present (or the exposed ones)
    const long N = static_cast<long>(members.size());
    long exposed = N;
    if (m_.loss_exposed_only) {
      if (fr.covered.size() != members.size())
        throw RecordError("the recording has no exposure flags");
      exposed = 0;
      for (size_t i = 0; i < members.size(); i++) exposed += fr.covered[i] ? 0 : 1;
    }
    loss_.assign(w_.slots.size(), 0.0);
    for (size_t i = 0; i < members.size(); i++)
      loss_[members[i]] = m_.loss_conductance(N, exposed, m_.loss_exposed_only && fr.covered[i]);
    radial_.step().begin(w_.slots.size(), step_new, w_.header.timestep);
    for (int k = 0; k < hearth::CONTACT_STATS; k++) stats_[k] = 0.0;
    if (hearth::bed_step(m_, radial_.step(), fr.dt, bed_, members, contacts_, loss_, ledger_,
                         stats_, g_) != contacts_.walls.size())
      throw RecordError("wall contacts out of the particles' order (frame at step " +
                        std::to_string(fr.step) + ")");
    for (size_t i = 0; i < members.size(); i++) content_[members[i]] = content(members[i]);
    for (size_t j = 0; j < w_.logged[f].size(); j++) {
      const int k = w_.logged[f][j];
      if (logged_[k]) continue;
      logged_[k] = 1;
      if (log) write_row(log, k, step_new);
    }
    step_ = step_new;
    last_ = &fr;
    last_present_ = &members;
    next_ = f + 1;
    return step_;
  }

  // Everything that changes between two updates, for a checkpoint
  // (replay_checkpoint.h): the step and the place in the recordings, the
  // cycles and the stream's rows taken, every slot's particle and shells,
  // the ledger; the conductances and the wrap's assignment follow from the
  // recordings (the assignment is kept too: it is made once, at the first wrap).
  void save(hearth::BinaryFile &f) const {
    f.put<int64_t>(w_.cycles() ? w_.start : -1);  // the cycle the replay plays (see load)
    f.put<uint64_t>(w_.frames.size());
    f.put<int64_t>(step_);
    f.put<uint64_t>(next_);
    f.put<int64_t>(cycles_);
    f.put<uint64_t>(stream_taken_);
    f.put<int32_t>(next_id_);
    f.put<int64_t>(last_ ? static_cast<int64_t>(last_ - w_.frames.data()) : -1);
    put_sized(f, T_);
    put_sized(f, flows_);
    put_sized(f, content_);
    put_sized(f, id_);
    put_sized(f, seen_);
    put_sized(f, logged_);
    put_sized(f, to_start_);
    put_sized(f, ledger_.flat());
    radial_.save(f);
  }

  void load(hearth::BinaryFile &f) {
    // the cycle follows from the recordings and --until: one within the
    // recordings plays them as recorded, one past them cycles from the end
    const int64_t cycle_start = f.get<int64_t>();
    const uint64_t frames = f.get<uint64_t>();
    const int64_t here = w_.cycles() ? w_.start : -1;
    if (cycle_start != here || frames != w_.frames.size()) {
      const auto said = [](int64_t start) {
        return start < 0 ? std::string("the recordings as recorded")
                         : "the cycle from step " + std::to_string(start);
      };
      throw RecordError(f.path() + ": the checkpoint's replay played " + said(cycle_start) +
                        ", this one plays " + said(here) +
                        " (an --until within the recordings and one past them differ): resume "
                        "to an --until on the checkpoint's side, or replay from the start");
    }
    step_ = f.get<int64_t>();
    next_ = f.get<uint64_t>();
    cycles_ = f.get<int64_t>();
    stream_taken_ = f.get<uint64_t>();
    next_id_ = f.get<int32_t>();
    const int64_t last = f.get<int64_t>();
    if (next_ > w_.frames.size() || last < -1 || last >= static_cast<int64_t>(w_.frames.size()) ||
        stream_taken_ > stream_.size())
      throw RecordError(f.path() + ": the checkpoint's place is not in these recordings");
    last_ = last < 0 ? NULL : &w_.frames[static_cast<size_t>(last)];
    last_present_ = last < 0 ? NULL : &w_.present[static_cast<size_t>(last)];
    const size_t S = w_.slots.size();
    get_sized(f, T_, "shells", S * n_);
    get_sized(f, flows_, "flows", flows_.size());
    get_sized(f, content_, "contents", S);
    get_sized(f, id_, "particles", S);
    get_sized(f, seen_, "steps seen", S);
    get_sized(f, logged_, "logged flags", S);
    get_sized(f, to_start_, "wrap assignment");
    std::vector<double> ledger;
    get_sized(f, ledger, "ledger entries", ledger_.flat().size());
    ledger_.assign(ledger.data(), nwall_);
    radial_.load(f);
  }

  double mean_surface_temperature() const {
    const std::vector<int> &P = last_present_ ? *last_present_ : w_.initial;
    double sum = 0.0;
    for (size_t i = 0; i < P.size(); i++) sum += T_[P[i] * n_ + n_ - 1];
    return P.empty() ? 0.0 : sum / static_cast<double>(P.size());
  }

  // DIR/particles.<step>.txt (replay_dump.h) of the particles present, at
  // an update with positions.
  void write_dump(const std::string &dir, const std::string &fix_id) const {
    if (!positions_now()) return;
    const std::vector<int> &P = *last_present_;
    const std::vector<double> &x = last_->x;
    const int cols = hearth::flow_columns(nwall_);
    write_particle_dump(dir, step_, fix_id, n_, nwall_, radial_, P.size(), [&](size_t i) {
      const int k = P[i];
      const DumpParticle d = {id_[k],      w_.slots[k].type,  &x[3 * i], w_.slots[k].radius,
                              &T_[k * n_], &flows_[k * cols], 0};
      return d;
    });
  }

 private:
  double content(int k) { return radial_.step().heat_content(bed_[k], w_.header.T_ref); }

  // A particle joins slot k at step `step`: a new one (the recorded tag while
  // the recordings are played the first time), at the feed's state.
  void join(int k, long long step) {
    const hearth::RecordedParticle &p = w_.slots[k];
    if (stream_path_.empty()) {
      for (int s = 0; s < n_; s++) T_[k * n_ + s] = T_feed_;
    } else {
      if (stream_taken_ >= stream_.size())
        throw RecordError("--feed-stream: '" + stream_path_ + "' holds " +
                          std::to_string(stream_.size()) + " particle(s), all taken by step " +
                          std::to_string(step) + ": the stream ran out");
      const hearth::DischargeRow &r = stream_[stream_taken_];
      const char *what = NULL;
      if (static_cast<int>(r.state.size()) != n_)
        what = "a thermal state of another size (shells, cells)";
      else if (r.type != p.type)
        what = "another atom type";
      else if (std::fabs(r.radius - p.radius) > 1e-9 * p.radius)
        what = "another radius";
      if (what)
        throw RecordError("--feed-stream: particle " + std::to_string(stream_taken_ + 1) + " of '" +
                          stream_path_ + "' has " + what + " than the particle joining at step " +
                          std::to_string(step));
      std::copy(r.state.begin(), r.state.end(), &T_[k * n_]);
      stream_taken_++;
    }
    id_[k] = cycles_ == 0 ? p.tag : next_id_++;
    seen_[k] = step;
    if (joins_)  // the stream's row (1-based; 0: at the feed temperature)
      std::fprintf(joins_, "%lld %d %zu\n", step, id_[k],
                   stream_path_.empty() ? size_t(0) : stream_taken_);
    logged_[k] = 0;
    content_[k] = content(k);
    typedef hearth::EnergyLedger E;
    ledger_.slot[E::CHARGED] += content_[k];
    ledger_.slot[E::STORED] += content_[k];
    ledger_.slot[E::N_CHARGED] += 1.0;
  }

  void write_row(FILE *log, int k, long long step) const {
    const hearth::RecordedParticle &p = w_.slots[k];
    const double *T = &T_[k * n_];
    const double mean = hearth::shell_mean_temperature(n_, T);
    hearth::write_discharge_row(log, step, w_.header.timestep, id_[k], seen_[k], T[n_ - 1], mean,
                                p.mass, p.radius, p.type, T, n_);
  }

  // Where the particles present at the window's end go: the cycle's first
  // slots, one least-squares assignment of places (the kinds and the logged
  // flags match by the choice of the cycle's start: only alike pairs allowed)
  void assign_wrap() {
    const std::vector<int> &E = w_.present.back(), &S0 = w_.start_present;
    const std::vector<double> &xe = w_.frames.back().x;
    const size_t N = S0.size();
    std::vector<double> cost(N * N);
    for (size_t i = 0; i < N; i++)
      for (size_t j = 0; j < N; j++) {
        double d2 = 0.0;
        for (int c = 0; c < 3; c++) {
          const double d = xe[3 * i + c] - w_.start_x[3 * j + c];
          d2 += d * d;
        }
        const double d = 2.0 * w_.slots[S0[j]].radius;
        const bool alike = w_.slots[E[i]].type == w_.slots[S0[j]].type &&
                           w_.slots[E[i]].radius == w_.slots[S0[j]].radius &&
                           w_.end_logged[i] == w_.start_logged[j];
        cost[i * N + j] = d2 / (d * d) + (alike ? 0.0 : kUnlike);
      }
    const std::vector<size_t> col = hearth::min_cost_assignment(cost, N);
    to_start_.resize(N);
    for (size_t i = 0; i < N; i++) {
      if (cost[i * N + col[i]] >= kUnlike)
        throw RecordError(
            "the window's end holds other particles (type, radius, logged) than "
            "its cycle's start (a bug)");
      to_start_[i] = S0[col[i]];
    }
  }
  static constexpr double kUnlike = 1e12;

  // The window's end: its particles move to the slots of its start.
  void wrap() {
    if (!w_.cycles())
      throw RecordError("the recordings end at step " + std::to_string(w_.frames.back().step) +
                        " with " + std::to_string(w_.present.back().size()) +
                        " particle(s), and no update of the window with positions "
                        "(record_positions) holds as many: it cannot be cycled; record a "
                        "longer window of the steady floor, or replay only to its end");
    if (to_start_.size() != w_.start_present.size()) assign_wrap();
    const std::vector<int> &E = w_.present.back();
    std::vector<double> T(E.size() * n_);
    std::vector<int> id(E.size());
    std::vector<long long> seen(E.size());
    std::vector<char> logged(E.size());
    std::vector<double> content(E.size());
    for (size_t i = 0; i < E.size(); i++) {
      std::copy(&T_[E[i] * n_], &T_[E[i] * n_] + n_, &T[i * n_]);
      id[i] = id_[E[i]];
      seen[i] = seen_[E[i]];
      logged[i] = logged_[E[i]];
      content[i] = content_[E[i]];
      id_[E[i]] = -1;
    }
    for (size_t i = 0; i < E.size(); i++) {
      const int k = to_start_[i];
      std::copy(&T[i * n_], &T[i * n_] + n_, &T_[k * n_]);
      id_[k] = id[i];
      seen_[k] = seen[i];
      logged_[k] = logged[i];
      content_[k] = content[i];
    }
    next_ = w_.cycle_begin;
    cycles_++;
  }

  const OpenWindow &w_;
  const hearth::ThermalModel m_;
  const int n_, nwall_;
  hearth::EnergyLedger ledger_;
  const double T_feed_;
  const std::vector<hearth::DischargeRow> stream_;
  const std::string stream_path_;
  size_t stream_taken_ = 0;
  FILE *joins_ = NULL;  // the join log (set_join_log), or none
  // per slot: shells, the particle's id (-1: empty), step seen, logged, content
  std::vector<double> T_, flows_, content_, loss_, g_;
  std::vector<int> id_;
  std::vector<long long> seen_;
  std::vector<char> logged_;
  int next_id_;
  hearth::RadialState radial_;  // the particle model: its step, the dump's model columns
  std::vector<hearth::BedParticle> bed_;
  hearth::BedContacts contacts_;
  double stats_[hearth::CONTACT_STATS];
  std::vector<std::vector<hearth::ContactConductance>> wall_h_, pair_h_;
  std::vector<int> to_start_;  // per particle present at the window's end: its slot at the start
  long long step_;
  size_t next_;
  long long cycles_ = 0;
  const hearth::ContactFrame *last_ = NULL;
  const std::vector<int> *last_present_ = NULL;
};

// The feed stream's rows (another floor's discharge log).
inline std::vector<hearth::DischargeRow> read_feed_stream(const std::string &path) {
  std::vector<hearth::DischargeRow> rows;
  if (path.empty()) return rows;
  std::ifstream in(path.c_str());
  if (!in)
    throw RecordError("--feed-stream: cannot read '" + path + "' (" + std::strerror(errno) + ")");
  std::ostringstream all;
  all << in.rdbuf();
  const int bad = hearth::parse_discharge_log(all.str(), rows);
  if (bad) throw RecordError(hearth::discharge_row_error("--feed-stream", path, bad));
  return rows;
}

}  // namespace hearth_replay

#endif
