// The recordings hearth-replay plays: consecutive contact recordings of the
// same particles, the last ones forming the window that is cycled.
#ifndef HEARTH_REPLAY_WINDOW_H
#define HEARTH_REPLAY_WINDOW_H

#include <string>
#include <vector>

#include "hearth_record.h"
#include "replay_options.h"

namespace hearth_replay {

using hearth::RecordError;

struct Window {
  hearth::ContactsHeader header;
  std::vector<hearth::ContactFrame> frames;  // prefix (played once), then the window
  size_t cycle_begin;                        // index of the window's first frame
  long long first;                           // step before the first frame
  long long start, end;                      // the window (cycled) covers (start, end]
};

// Consecutive recordings of the same particles; the last one is the window.
inline Window read_window(const std::vector<std::string> &paths, size_t cycled) {
  if (cycled < 1 || cycled > paths.size())
    usage_error("--cycle must be between 1 and the number of --contacts files (" +
                std::to_string(paths.size()) + "), got " + std::to_string(cycled));
  Window w;
  const hearth::ContactFrame *last = NULL;
  for (size_t k = 0; k < paths.size(); k++) {
    hearth::BinaryFile f(paths[k], "rb");
    const hearth::ContactsHeader h = hearth::read_contacts_header(f);
    if (k == 0) {
      w.header = h;
      w.first = h.window_start_step;
    } else {
      bool same = h.particles.size() == w.header.particles.size();
      for (size_t i = 0; same && i < h.particles.size(); i++)
        same = h.particles[i].tag == w.header.particles[i].tag;
      if (!same) throw RecordError(paths[k] + ": other particles than " + paths[0]);
      if (h.window_start_step != last->step)
        throw RecordError(paths[k] + ": starts at step " + std::to_string(h.window_start_step) +
                          ", the recording before ends at " + std::to_string(last->step));
    }
    if (k + cycled == paths.size()) {
      w.cycle_begin = w.frames.size();      // the first of the cycled recordings
      w.start = h.window_start_step;
    }
    hearth::ContactFrame fr;
    const size_t natoms = h.particles.size();
    long long prev = h.window_start_step;
    const size_t before = w.frames.size();
    while (hearth::read_frame(f, natoms, h.ncells > 0, h.model.loss_exposed_only, fr)) {
      if (fr.step <= prev) throw RecordError(paths[k] + ": frames out of order");
      prev = fr.step;
      w.frames.push_back(fr);
    }
    if (w.frames.size() == before) throw RecordError(paths[k] + ": no frames (empty window)");
    if (w.frames.back().x.empty())
      throw RecordError(paths[k] + ": the last frame has no positions (window not closed?)");
    last = &w.frames.back();
  }
  w.end = w.frames.back().step;
  return w;
}

}  // namespace hearth_replay

#endif
