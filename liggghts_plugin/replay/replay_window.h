// The recordings hearth-replay plays: consecutive contact recordings of the
// same particles, the last ones forming the window that is cycled, and
// optionally further windows of the same particles from other realisations
// of the bed (--window), cycled after it in turn.
#ifndef HEARTH_REPLAY_WINDOW_H
#define HEARTH_REPLAY_WINDOW_H

#include <string>
#include <vector>

#include "hearth_record.h"
#include "replay_options.h"

namespace hearth_replay {

using hearth::RecordError;

// One cycled window: frames [begin, end) of Window::frames, covering the
// steps (start, stop] of its own recording.
struct Segment {
  std::string path;
  size_t begin, end;
  long long start, stop;
  long long length() const { return stop - start; }
};

struct Window {
  hearth::ContactsHeader header;
  std::vector<hearth::ContactFrame> frames;  // prefix (played once), then the windows
  std::vector<long long> prev_step;          // per frame: the step its thermal update starts at
  std::vector<Segment> segments;             // the cycled windows, in the order played
  size_t cycle_begin;                        // index of the first window's first frame
  long long first;                           // step before the first frame
  long long start;                           // the first window starts after this step
  // The replay's steps of one whole cycle (every window once).
  long long cycle_length() const {
    long long L = 0;
    for (size_t s = 0; s < segments.size(); s++) L += segments[s].length();
    return L;
  }
  // The frame a replay at `step` plays next and the window it is in
  // (segment -1: the prefix); throws if `step` falls between two updates.
  void locate(long long step, size_t &next, int &segment) const {
    if (step < start) {
      next = 0;
      while (next < cycle_begin && frames[next].step <= step) next++;
      if ((next == 0 ? first : frames[next - 1].step) != step) between(step);
      segment = -1;
      return;
    }
    long long phase = (step - start) % cycle_length();
    for (size_t s = 0; s < segments.size(); s++) {
      const Segment &g = segments[s];
      if (phase >= g.length()) {
        phase -= g.length();
        continue;
      }
      next = g.begin;
      while (next < g.end && frames[next].step - g.start <= phase) next++;
      if ((next == g.begin ? 0 : frames[next - 1].step - g.start) != phase) between(step);
      if (next == g.end) {  // exactly at this window's end: the next one begins
        s = (s + 1) % segments.size();
        next = segments[s].begin;
      }
      segment = static_cast<int>(s);
      return;
    }
  }

 private:
  [[noreturn]] static void between(long long step) {
    throw RecordError("state step " + std::to_string(step) +
                      " falls between two recorded thermal updates");
  }
};

// Frames of one recording appended to w; returns the step before its first.
// `like`: the recording w's header came from (NULL: this one is the first).
inline long long read_recording(const std::string &path, Window &w, const std::string *like) {
  hearth::BinaryFile f(path, "rb");
  const hearth::ContactsHeader h = hearth::read_contacts_header(f);
  if (!like) {
    w.header = h;
    w.first = h.window_start_step;
  } else {
    const hearth::ContactsHeader &a = w.header;
    bool same = h.particles.size() == a.particles.size();
    for (size_t i = 0; same && i < h.particles.size(); i++)
      same = h.particles[i].tag == a.particles[i].tag &&
             h.particles[i].type == a.particles[i].type &&
             h.particles[i].radius == a.particles[i].radius &&
             h.particles[i].mass == a.particles[i].mass;
    if (!same) throw RecordError(path + ": other particles than " + *like);
    if (!h.same_model(a))
      throw RecordError(path +
                        ": recorded with another model (cells, shells, walls, facet groups "
                        "(wall_facets), time step or loss share) than " +
                        *like);
  }
  if (h.open)
    throw RecordError(path +
                      ": a fed floor's recording (particles join and leave): "
                      "hearth-replay plays it as an open floor (replay_open.h), not with "
                      "other windows or a batch's");
  hearth::ContactFrame fr;
  size_t natoms = h.particles.size();
  long long prev = h.window_start_step;
  const size_t before = w.frames.size();
  while (hearth::read_frame(f, natoms, hearth::FrameLayout(h), fr)) {
    if (fr.step <= prev) throw RecordError(path + ": frames out of order");
    w.prev_step.push_back(prev);
    prev = fr.step;
    w.frames.push_back(fr);
  }
  if (w.frames.size() == before) throw RecordError(path + ": no frames (empty window)");
  if (w.frames.back().x.empty())
    throw RecordError(path + ": the last frame has no positions (window not closed?)");
  return h.window_start_step;
}

// Consecutive recordings of the same particles (`paths`, the last `cycled`
// of them the window), then `others`: one window each, of the same particles
// and model, from other realisations of the bed.
// window_end >= 0: the window ends at that recorded step, the last
// recording's later frames left out (a shorter window of the same mechanics).
inline Window read_window(const std::vector<std::string> &paths, size_t cycled,
                          const std::vector<std::string> &others = std::vector<std::string>(),
                          long long window_end = -1) {
  if (cycled < 1 || cycled > paths.size())
    usage_error("--cycle must be between 1 and the number of --contacts files (" +
                std::to_string(paths.size()) + "), got " + std::to_string(cycled));
  Window w;
  for (size_t k = 0; k < paths.size(); k++) {
    const size_t before = w.frames.size();
    const long long start = read_recording(paths[k], w, k == 0 ? NULL : &paths[0]);
    if (k > 0 && start != w.frames[before - 1].step)
      throw RecordError(paths[k] + ": starts at step " + std::to_string(start) +
                        ", the recording before ends at " +
                        std::to_string(w.frames[before - 1].step));
    if (k + cycled == paths.size()) {
      w.cycle_begin = before;  // the first of the cycled recordings
      w.start = start;
    }
  }
  if (window_end >= 0) {
    size_t keep = w.frames.size();
    while (keep > w.cycle_begin && w.frames[keep - 1].step > window_end) keep--;
    if (keep == w.cycle_begin || w.frames[keep - 1].step != window_end)
      throw RecordError("--window-end " + std::to_string(window_end) +
                        ": not a recorded thermal "
                        "update of the window (steps " +
                        std::to_string(w.start) + " to " + std::to_string(w.frames.back().step) +
                        ")");
    if (w.frames[keep - 1].x.empty())
      throw RecordError("--window-end " + std::to_string(window_end) +
                        ": that update has no positions (record_positions)");
    w.frames.resize(keep);
    w.prev_step.resize(keep);
  }
  w.segments.push_back(
      Segment{paths.back(), w.cycle_begin, w.frames.size(), w.start, w.frames.back().step});
  for (size_t k = 0; k < others.size(); k++) {
    const size_t before = w.frames.size();
    const long long start = read_recording(others[k], w, &paths[0]);
    w.segments.push_back(Segment{others[k], before, w.frames.size(), start, w.frames.back().step});
  }
  return w;
}

}  // namespace hearth_replay

#endif
