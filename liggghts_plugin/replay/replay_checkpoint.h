// hearth-replay's checkpoints: everything a batch replay holds between two
// recorded updates, so that a run stopped (a session's end, a crash) continues
// exactly where its last checkpoint was, to the bit (`--checkpoint FILE
// --checkpoint-every N`, `--resume FILE`).
//
// The file: the magic, the command line that defines the replay (every option
// but --until, --progress-every, the checkpoints' and --resume: a resume
// with other recordings, another model or other outputs is refused, naming
// the first option that differs; input files with their sizes and times), the
// length of the ledger file at the checkpoint and the wall time so far, then
// the replay's own state (Replay::save).  Written to
// FILE.part and renamed, so a checkpoint on disk is always whole.
#ifndef HEARTH_REPLAY_CHECKPOINT_H
#define HEARTH_REPLAY_CHECKPOINT_H

#include <sys/stat.h>
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include "hearth_record.h"

namespace hearth_replay {

// the last character is the format version (check_magic)
static const char kCheckpointMagic[17] = "HEARTH-RESUMEFM2";

// The options a resume may change: where the run ends and how it reports.
inline bool changes_on_resume(const std::string &option) {
  static const std::set<std::string> free = {"--until", "--progress-every", "--checkpoint",
                                             "--checkpoint-every", "--resume"};
  return free.count(option) > 0;
}

// The options naming input files: a checkpoint also holds their sizes and
// modification times, so that a recording made again under the same name is
// not continued.
inline bool names_input(const std::string &option) {
  static const std::set<std::string> inputs = {"--contacts", "--window", "--state", "--match",
                                               "--feed-stream"};
  return inputs.count(option) > 0;
}

// The command line's options that fix the replay, "--name value" each, in
// order (an input file with its size and time), and the format of this build.
inline std::vector<std::string> replay_definition(int argc, char **argv) {
  std::vector<std::string> out;
  out.push_back(std::string("format ") + kCheckpointMagic + ", " + hearth::kContactsMagic + ", " +
                hearth::kStateMagic);
  for (int i = 1; i + 1 < argc; i += 2) {
    if (changes_on_resume(argv[i])) continue;
    std::string item = std::string(argv[i]) + " " + argv[i + 1];
    struct stat st;
    if (names_input(argv[i]) && stat(argv[i + 1], &st) == 0)
      item += " (" + std::to_string(static_cast<long long>(st.st_size)) + " bytes, modified " +
              std::to_string(static_cast<long long>(st.st_mtime)) + ")";
    out.push_back(item);
  }
  return out;
}

inline void put_string(hearth::BinaryFile &f, const std::string &s) {
  f.put<uint64_t>(s.size());
  if (!s.empty()) f.write(s.data(), s.size());
}

inline std::string get_string(hearth::BinaryFile &f) {
  const uint64_t n = f.get<uint64_t>();
  if (n > (1u << 26)) throw hearth::RecordError(f.path() + ": corrupt checkpoint (a string)");
  std::string s(n, '\0');
  if (n) f.read(&s[0], n);
  return s;
}

template <class T>
void put_sized(hearth::BinaryFile &f, const std::vector<T> &v) {
  f.put<uint64_t>(v.size());
  f.put_vector(v);
}

// A vector written by put_sized; `expected` (if not SIZE_MAX) its length.
template <class T>
void get_sized(hearth::BinaryFile &f, std::vector<T> &v, const char *what,
               size_t expected = static_cast<size_t>(-1)) {
  const uint64_t n = f.get<uint64_t>();
  if (expected != static_cast<size_t>(-1) && n != expected)
    throw hearth::RecordError(f.path() + ": the checkpoint's " + what + " hold " +
                              std::to_string(n) + " values, this replay " +
                              std::to_string(expected));
  if (n > (uint64_t(1) << 34) / sizeof(T))
    throw hearth::RecordError(f.path() + ": corrupt checkpoint (" + what + ")");
  f.get_vector(v, static_cast<size_t>(n));
}

// The checkpoint's head: the replay's definition and the ledger file's length.
struct CheckpointHead {
  std::vector<std::string> definition;
  int64_t ledger_bytes = 0;
  double wall_seconds = 0.0;       // the replay's wall time up to the checkpoint, over its parts
  std::vector<int64_t> log_bytes;  // a fed floor's: its discharge log's and join log's lengths
  // a fed floor's: the row at --until, off the ledger's cadence, is not in
  // ledger_bytes (a longer replay has no row there; the same --until writes it again)
  bool until_row = false;
};

inline void write_checkpoint_head(hearth::BinaryFile &f, const CheckpointHead &h) {
  f.write(kCheckpointMagic, 16);
  f.put<uint64_t>(h.definition.size());
  for (size_t k = 0; k < h.definition.size(); k++) put_string(f, h.definition[k]);
  f.put(h.ledger_bytes);
  f.put(h.wall_seconds);
  put_sized(f, h.log_bytes);
  f.put<int32_t>(h.until_row ? 1 : 0);
}

// Reads the head and refuses a checkpoint of another replay than `definition`.
inline CheckpointHead read_checkpoint_head(hearth::BinaryFile &f,
                                           const std::vector<std::string> &definition) {
  const char version = hearth::check_magic(f, kCheckpointMagic, '1');
  // the definition names the format: a version-1 checkpoint names its own
  std::vector<std::string> expected = definition;
  if (!expected.empty() && version != kCheckpointMagic[15]) {
    const size_t at = expected[0].find(kCheckpointMagic);
    if (at != std::string::npos) expected[0][at + 15] = version;
  }
  CheckpointHead h;
  const uint64_t n = f.get<uint64_t>();
  if (n > 100000) throw hearth::RecordError(f.path() + ": corrupt checkpoint (its options)");
  for (uint64_t k = 0; k < n; k++) h.definition.push_back(get_string(f));
  h.ledger_bytes = f.get<int64_t>();
  h.wall_seconds = f.get<double>();
  if (version >= '2') {
    get_sized(f, h.log_bytes, "log lengths");
    h.until_row = f.get<int32_t>() != 0;
  }
  for (size_t k = 0; k < std::max(h.definition.size(), expected.size()); k++) {
    const std::string was = k < h.definition.size() ? h.definition[k] : "(nothing)";
    const std::string now = k < expected.size() ? expected[k] : "(nothing)";
    if (was != now)
      throw hearth::RecordError("--resume " + f.path() +
                                ": the checkpoint is of another replay: '" + was + "' there, '" +
                                now +
                                "' here (a resume takes the same options but --until, "
                                "--progress-every, --checkpoint and --checkpoint-every)");
  }
  return h;
}

}  // namespace hearth_replay

#endif
