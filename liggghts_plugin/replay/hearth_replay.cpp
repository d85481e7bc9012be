// hearth-replay: the steady-state replay of fix heat/shells.
//
// Reads a window of contacts recorded by `fix heat/shells ... record PREFIX
// START END` (hearth_record.h) and a shell state, then advances the shell
// temperatures of every particle by replaying the window cyclically, with
// the thermal update of the coupled fix (hearth_thermal_step.h) and its
// energy ledger.  Writes LIGGGHTS-format particle dumps (positions from the
// recorded frame of the same phase) and ledger rows in the deck's format.
//
//   hearth-replay --contacts PREFIX.contacts --state PREFIX.end.state
//                 --until STEP --out DIR [options]   (--help lists them)
//
//   replay_options.h     the command line
//   replay_window.h      reading the recordings
//   replay_assignment.h  one function per assignment strategy
//   replay.h             the state, its step and its outputs
// Every option: liggghts_plugin/replay/README.md.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

#include "replay.h"
#include "replay_checkpoint.h"
#include "replay_open.h"
#include "replay_options.h"
#include "replay_window.h"

using namespace hearth_replay;

namespace {

// The directory `path` (given by `option`) exists and is writable: created
// if missing (its parent must exist), else a RecordError naming the path
// and the reason.  Checked at start-up, before any update.
void writable_directory(const std::string &path, const char *option) {
  if (mkdir(path.c_str(), 0777) != 0 && errno != EEXIST)
    throw RecordError(std::string(option) + ": cannot create directory '" + path + "' (" +
                      std::strerror(errno) + ")");
  struct stat st;
  if (stat(path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw RecordError(std::string(option) + ": '" + path + "' is not a directory");
  if (access(path.c_str(), W_OK | X_OK) != 0)
    throw RecordError(std::string(option) + ": cannot write in '" + path + "' (" +
                      std::strerror(errno) + ")");
}

// The recorded model with the options that change it (loss, gas, walls,
// near contacts), checked against what the recording holds.
hearth::ThermalModel configured(hearth::ThermalModel model, const Options &o) {
  if (o.have_alpha) model.alpha_A = o.alpha_A;
  if (o.have_ambient) model.T_ambient = o.T_ambient;
  if (o.have_lambda_gas) model.lambda_gas = o.lambda_gas;
  if (!o.conductance.empty()) {
    model.use_solid = o.conductance != "gas";
    model.use_gas = o.conductance != "solid";
  }
  if (!o.pp.empty()) model.particle_particle = o.pp == "on";
  if (o.loss_share == "exposed" && !model.loss_exposed_only)
    usage_error("--loss-share exposed: " + o.contacts[0] +
                " was recorded with heat_loss_share "
                "all and holds no exposure; record with heat_loss_share exposed");
  if (!o.loss_share.empty()) model.loss_exposed_only = o.loss_share == "exposed";
  if (o.near_contact > model.near_cutoff)
    usage_error("--near-contact " + std::to_string(o.near_contact) + ": " + o.contacts[0] +
                " holds the near contacts up to a cutoff of " + std::to_string(model.near_cutoff) +
                " only (fix heat/shells near_contact); give at most that");
  if (o.near_contact >= 0.0) model.near_cutoff = o.near_contact;
  if (o.flat_walls == "yes")
    for (size_t w = 0; w < model.walls.size(); w++) model.walls[w].radius = 0.0;
  if (o.flat_walls == "facets" && model.facets.empty())
    usage_error("--flat-walls facets: " + o.contacts[0] +
                " holds no facet groups (fix heat/walls wall_facets); nothing to flatten");
  if (!o.flat_walls.empty())
    for (size_t g = 0; g < model.facets.size(); g++) model.facets[g].radius = 0.0;
  if (model.alpha_A > 0.0 && !(model.T_ambient > 0.0))
    usage_error("a loss term (alpha*A > 0) needs --ambient K (the recording has none)");
  return model;
}

// A text output of the run a checkpoint continues (its ledger, a fed floor's
// discharge and join logs): FILE.part (a stopped run) or FILE (one that
// reached its --until), cut back to what was written by the checkpoint and
// opened to append.
// Checked first for every output (check_resumable), so that a refused
// resume leaves them all as they were.
void check_resumable(const std::string &output, int64_t bytes, const std::string &checkpoint) {
  const std::string part = output + ".part";
  struct stat st;
  if (stat(part.c_str(), &st) != 0 && stat(output.c_str(), &st) != 0)
    throw RecordError("--resume " + checkpoint + ": neither " + part + " nor " + output +
                      " is there to continue (give the outputs of the run it checkpointed)");
  if (st.st_size < bytes)
    throw RecordError("--resume " + checkpoint + ": " + output + " holds " +
                      std::to_string(st.st_size) + " bytes, fewer than the " +
                      std::to_string(bytes) + " written by the checkpoint");
}

FILE *resumed_output(const std::string &output, int64_t bytes, const std::string &checkpoint) {
  check_resumable(output, bytes, checkpoint);
  const std::string part = output + ".part";
  struct stat st;
  if (stat(part.c_str(), &st) != 0 && std::rename(output.c_str(), part.c_str()) != 0)
    throw RecordError(part + ": cannot rename from " + output + " (" + std::strerror(errno) + ")");
  if (truncate(part.c_str(), bytes) != 0)
    throw RecordError(part + ": cannot cut back (" + std::strerror(errno) + ")");
  FILE *fp = std::fopen(part.c_str(), "a");
  if (!fp) throw RecordError(part + ": cannot write (" + std::strerror(errno) + ")");
  if (std::fseek(fp, 0, SEEK_END) != 0)  // ftell of the rows written: from the end
    throw RecordError(part + ": cannot seek (" + std::strerror(errno) + ")");
  return fp;
}

// The rows written to the ledger so far [bytes].
long ledger_length(FILE *ledger, const std::string &path) {
  if (std::fflush(ledger) != 0) throw RecordError(path + ".part: write failed");
  const long bytes = std::ftell(ledger);
  if (bytes < 0)
    throw RecordError(path + ".part: cannot tell its length (" + std::strerror(errno) + ")");
  return bytes;
}

// The first step after s on the grid origin + k every (k whole); never, for
// every <= 0 (an output not asked for).
long long next_after(long long s, long long origin, long long every) {
  return every > 0 ? origin + ((s - origin) / every + 1) * every
                   : std::numeric_limits<long long>::max();
}

// The replay's state with the ledger's length (its rows up to the checkpoint)
// into FILE.part, then renamed.
template <class AnyReplay>
void write_checkpoint(const std::string &path, const CheckpointHead &head,
                      const AnyReplay &replay) {
  hearth::write_whole(path, [&](hearth::BinaryFile &f) {
    write_checkpoint_head(f, head);
    replay.save(f);
  });
}

// A batch replay's head: its definition, the ledger's length, the wall time.
CheckpointHead batch_head(const std::vector<std::string> &definition, long ledger_bytes,
                          double wall_seconds) {
  CheckpointHead head;
  head.definition = definition;
  head.ledger_bytes = ledger_bytes;
  head.wall_seconds = wall_seconds;
  return head;
}

// A fed floor's recordings (replay_open.h): played once, the last cyclically
// from its end on; the discharge log, ledger rows and dumps as the deck's.
int run_open(const Options &o, const std::vector<std::string> &definition) {
  if (!o.windows.empty() || o.cycle != 1 || o.window_end >= 0 || o.mix_seed >= 0 ||
      !o.match_state.empty() || o.stitch || o.radial || o.cells > 0 || o.cell_shells > 0 ||
      o.merge_updates != 1)
    usage_error("a fed floor's recording (" + o.contacts[0] +
                ") is played update by update, its window cycled with the particles moved to the "
                "nearest slots of its start: --window, --cycle, --window-end, --mix, --match, "
                "--stitch, --radial, --cells, --cell-shells and --merge-updates do not apply");
  const hearth::ShellState state = hearth::read_state(o.state);
  if (!state.open)
    usage_error("--state " + o.state + ": not a fed floor's state (record it with this build)");
  const OpenWindow w = read_open_window(o.contacts, state.logged, o.cycle_from, o.until, o.period);
  if (w.header.directions())
    usage_error(o.contacts[0] +
                ": a fed floor with cells; its replay is radial only (record "
                "it without cells)");
  const hearth::ThermalModel model = configured(w.header.model, o);
  if (o.until <= state.step)
    usage_error("--until " + std::to_string(o.until) + " must be after the state's step " +
                std::to_string(state.step));
  double T_feed = o.feed_temperature > 0.0 ? o.feed_temperature : w.header.T_feed;
  if (o.feed_stream.empty() && !(T_feed > 0.0))
    usage_error(o.contacts[0] +
                " was fed from a stream (feed_stream): give --feed-stream FILE "
                "or --feed-temperature K");
  const std::vector<hearth::DischargeRow> stream = read_feed_stream(o.feed_stream);
  OpenReplay replay(w, model, state, T_feed, stream, o.feed_stream);
  const std::string log_path =
      o.discharge_log.empty() ? o.out + "/discharge_log.txt" : o.discharge_log;
  const std::string join_path = o.join_log.empty() ? o.out + "/join_log.txt" : o.join_log;
  if (join_path == log_path || join_path == o.feed_stream)
    usage_error("--join-log " + join_path +
                " names the file of --discharge-log or --feed-stream; give it its own");
  const long long window = w.cycle_length();
  // the default cadences: the cycle, or the recordings (not --until, which a resume may change)
  const long long span = window > 0 ? window : w.frames.back().step - state.step;
  const long long ledger_every = o.ledger_every > 0 ? o.ledger_every : span;
  const long long progress_every = o.progress_every > 0 ? o.progress_every : span;
  FILE *log = NULL, *joins = NULL, *ledger = NULL;
  double wall_before = 0.0;  // a resumed replay's wall time in its earlier parts [s]
  bool until_row = false;    // the checkpoint's row at --until is to be written again
  if (!o.resume.empty()) {   // where the checkpoint was, exactly
    hearth::BinaryFile f(o.resume, "rb");
    const CheckpointHead head = read_checkpoint_head(f, definition);
    if (head.log_bytes.size() != 2)
      throw RecordError("--resume " + o.resume + ": a batch replay's checkpoint; " + o.contacts[0] +
                        " is a fed floor's recording");
    replay.load(f);
    if (o.until < replay.step())
      usage_error("--until " + std::to_string(o.until) + " is before the checkpoint's step " +
                  std::to_string(replay.step()) + " (" + o.resume + ")");
    check_resumable(log_path, head.log_bytes[0], o.resume);
    check_resumable(join_path, head.log_bytes[1], o.resume);
    ledger = resumed_output(o.ledger, head.ledger_bytes, o.resume);
    log = resumed_output(log_path, head.log_bytes[0], o.resume);
    joins = resumed_output(join_path, head.log_bytes[1], o.resume);
    wall_before = head.wall_seconds;
    until_row = head.until_row && replay.step() >= o.until;
    std::printf("hearth-replay: resumed from %s at step %lld, after %.3f s of wall\n",
                o.resume.c_str(), replay.step(), wall_before);
  } else {
    log = std::fopen((log_path + ".part").c_str(), "w");
    if (!log) throw RecordError(log_path + ".part: cannot write (" + std::strerror(errno) + ")");
    hearth::write_discharge_log_header(  // NaN: where the recorded floor logged them
        log, ("hearth-replay of " + o.contacts.back()).c_str(),
        std::numeric_limits<double>::quiet_NaN());
    joins = std::fopen((join_path + ".part").c_str(), "w");
    if (!joins) throw RecordError(join_path + ".part: cannot write (" + std::strerror(errno) + ")");
    std::fprintf(joins,
                 "# hearth-replay of %s: each joining particle once\n"
                 "# step tag stream_row (the row of %s it took, 1-based in its order (step, "
                 "tag); 0: at the feed temperature)\n",
                 o.contacts.back().c_str(),
                 o.feed_stream.empty() ? "the feed stream" : o.feed_stream.c_str());
    ledger = std::fopen((o.ledger + ".part").c_str(), "w");
    if (!ledger) throw RecordError(o.ledger + ".part: cannot write (" + std::strerror(errno) + ")");
    std::fprintf(ledger, "# hearth-replay of the fed floor %s from %s (cycled steps %lld..%lld)\n",
                 o.contacts.back().c_str(), o.state.c_str(), w.start,
                 static_cast<long long>(w.frames.back().step));
  }
  replay.set_join_log(joins);
  std::printf(
      "hearth-replay: a fed floor, %zu particle histories, %zu recorded updates played once, "
      "then %zu of them (%lld steps, %zu particles at their ends) cyclically; from step %lld "
      "to %lld\n",
      w.slots.size(), w.frames.size(), w.cycles() ? w.frames.size() - w.cycle_begin : 0, window,
      w.present.back().size(), replay.step(), o.until);
  std::fflush(stdout);
  const long long window_steps = w.window_steps;
  if (w.cycles() && 2 * window < window_steps)
    std::printf(
        "hearth-replay: WARNING: the cycle covers only %lld of the window's %lld steps: its "
        "end's %zu particles are held again only late in it (was the floor steady?)\n",
        window, window_steps, w.present.back().size());
  // the row of the start, as the deck's ledger has one; a resumed run's rows
  // and checkpoints continue the cadences of the run from the state
  if (o.resume.empty())
    write_ledger_row(ledger, state.step, w.header.timestep, replay.mean_surface_temperature(),
                     replay.ledger());
  if (until_row)
    write_ledger_row(ledger, replay.step(), w.header.timestep, replay.mean_surface_temperature(),
                     replay.ledger());
  const auto t0 = std::chrono::steady_clock::now();
  const auto wall = [&]() {
    return wall_before +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const long long first = replay.step();
  long long next_progress = next_after(first, state.step, progress_every),
            next_ledger = next_after(first, state.step, ledger_every);
  long long next_checkpoint = next_after(first, 0, o.checkpoint_every);
  const std::string dumps = o.out + "/dump";
  while (replay.step() < o.until) {
    const long long s = replay.advance(log);
    if (o.dump_every > 0 && s % o.dump_every == 0) replay.write_dump(dumps, o.fix_id);
    const bool on_cadence = s >= next_ledger;
    const bool checkpoint_due = !o.checkpoint.empty() && (s >= next_checkpoint || s >= o.until);
    CheckpointHead head;
    if (checkpoint_due) {  // the lengths before a row off the cadence (at --until)
      head.definition = definition;
      head.ledger_bytes = ledger_length(ledger, o.ledger);
      head.until_row = !on_cadence;
    }
    if (on_cadence || s >= o.until) {
      write_ledger_row(ledger, s, w.header.timestep, replay.mean_surface_temperature(),
                       replay.ledger());
      while (next_ledger <= s) next_ledger += ledger_every;
    }
    if (s >= next_progress || s >= o.until) {
      const double frac = double(s - first) / double(o.until - first);
      const double elapsed = wall() - wall_before;
      std::printf(
          "hearth-replay: step %lld (t = %.2f min), T_mean %.3f K, %zu particles, %.0f%%, "
          "elapsed %.1f s, left ~%.1f s\n",
          s, s * w.header.timestep / 60.0, replay.mean_surface_temperature(), replay.present(),
          100.0 * frac, wall(), frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0);
      std::fflush(stdout);
      while (next_progress <= s) next_progress += progress_every;
    }
    if (checkpoint_due) {
      if (on_cadence) head.ledger_bytes = ledger_length(ledger, o.ledger);
      head.log_bytes = {ledger_length(log, log_path), ledger_length(joins, join_path)};
      head.wall_seconds = wall();
      write_checkpoint(o.checkpoint, head, replay);
      next_checkpoint = next_after(s, 0, o.checkpoint_every);
    }
  }
  if (std::fclose(log) != 0) throw RecordError(log_path + ".part: write failed");
  if (std::fclose(joins) != 0) throw RecordError(join_path + ".part: write failed");
  if (std::fclose(ledger) != 0) throw RecordError(o.ledger + ".part: write failed");
  hearth::publish_part(log_path);
  hearth::publish_part(join_path);
  hearth::publish_part(o.ledger);
  std::printf(
      "hearth-replay: reached step %lld after %lld cycles, closure %.3g J of %.6g J "
      "stored\n",
      replay.step(), replay.cycles(), hearth::ledger_closure(replay.ledger()),
      replay.ledger().slot[hearth::EnergyLedger::STORED]);
  return 0;
}

}  // namespace

int main(int argc, char **argv) {
  const Options o = parse(argc, argv);
  const std::vector<std::string> definition = replay_definition(argc, argv);
  try {
    writable_directory(o.out, "--out");
    if (o.dump_every > 0) writable_directory(o.out + "/dump", "--out (its dumps)");
    if (is_open_recording(o.contacts[0])) return run_open(o, definition);
    if (!o.feed_stream.empty() || o.feed_temperature > 0.0 || !o.discharge_log.empty() ||
        !o.join_log.empty() || o.cycle_from >= 0 || o.period > 0)
      usage_error(
          "--feed-stream, --feed-temperature, --discharge-log, --join-log, --cycle-from and "
          "--period are for a fed floor's recording; " +
          o.contacts[0] + " is a batch's");
    Window w = read_window(o.contacts, static_cast<size_t>(o.cycle), o.windows, o.window_end);
    hearth::ShellState state = hearth::read_state(o.state);
    if (o.radial) {  // the cells' recording by the radial model: the shells (their means) only
      if (!w.header.directions())
        usage_error("--radial: " + o.contacts[0] + " was recorded by the radial model already");
      w.header.ncells = w.header.ncell_shells = 0;
      state.nodes = 0;
      state.cellT.clear();
      state.q.clear();
    }
    if (o.cells > 0 || o.cell_shells > 0) {  // the same mechanics on another partition
      const char *option = o.cells > 0 && o.cell_shells > 0 ? "--cells/--cell-shells"
                           : o.cells > 0                    ? "--cells"
                                                            : "--cell-shells";
      if (o.radial) usage_error(std::string(option) + " and --radial exclude each other");
      if (!w.header.directions())
        usage_error(std::string(option) + ": " + o.contacts[0] +
                    " was recorded by the radial model (no orientations to resolve)");
      if (o.cells == 3 || o.cells > hearth::kMaxCells)
        usage_error("--cells must be 1, 2 or 4 to " + std::to_string(hearth::kMaxCells) +
                    " (cells per shell), got " + std::to_string(o.cells));
      if (o.cell_shells > w.header.ncell_shells)
        usage_error("--cell-shells must be 1 to the recording's " +
                    std::to_string(w.header.ncell_shells) + " (shells with cells), got " +
                    std::to_string(o.cell_shells));
      const int cells = o.cells > 0 ? static_cast<int>(o.cells) : w.header.ncells;
      const int cell_shells =
          o.cell_shells > 0 ? static_cast<int>(o.cell_shells) : w.header.ncell_shells;
      if (cells != w.header.ncells || cell_shells != w.header.ncell_shells)  // else as recorded
        hearth::regrid_cells(state, w.header.ncell_shells, w.header.ncells, cell_shells, cells,
                             o.state, option);
      w.header.ncells = cells;
      w.header.ncell_shells = cell_shells;
    }
    const hearth::ThermalModel model = configured(w.header.model, o);
    if (o.until <= state.step)
      usage_error("--until " + std::to_string(o.until) + " must be after the state's step " +
                  std::to_string(state.step));

    Replay replay(w, model, state);
    if (o.mix_seed >= 0) replay.enable_mixing(static_cast<unsigned long long>(o.mix_seed));
    replay.set_match_key(o.match_on == "mean" ? Replay::MEAN : Replay::SURFACE);
    if (o.stitch) replay.enable_stitching(o.spread, static_cast<unsigned long long>(o.seed));
    if (o.match_state == "self") {
      replay.enable_matching(NULL);
    } else if (!o.match_state.empty()) {
      const hearth::ShellState start = hearth::read_state(o.match_state);
      replay.enable_matching(&start);
    }
    replay.begin();
    replay.merge_updates(static_cast<int>(o.merge_updates));
    const long long window = w.cycle_length();
    const long long ledger_every = o.ledger_every > 0 ? o.ledger_every : window;
    const long long progress_every = o.progress_every > 0 ? o.progress_every : window;
    const std::string dumps = o.out + "/dump";
    FILE *ledger = NULL;
    double wall_before = 0.0;  // a resumed replay's wall time in its earlier parts [s]
    if (!o.resume.empty()) {   // where the checkpoint was, exactly
      hearth::BinaryFile f(o.resume, "rb");
      const CheckpointHead head = read_checkpoint_head(f, definition);
      replay.load(f);
      if (o.until < replay.step())
        usage_error("--until " + std::to_string(o.until) + " is before the checkpoint's step " +
                    std::to_string(replay.step()) + " (" + o.resume + ")");
      ledger = resumed_output(o.ledger, head.ledger_bytes, o.resume);
      wall_before = head.wall_seconds;
      std::printf("hearth-replay: resumed from %s at step %lld, after %.3f s of wall\n",
                  o.resume.c_str(), replay.step(), wall_before);
      // the checkpoint of a replay that reached this --until: its last row, if off the cadence
      if (replay.step() == o.until && o.until % ledger_every != 0)
        write_ledger_row(ledger, o.until, w.header.timestep, replay.mean_surface_temperature(),
                         replay.ledger());
    } else {
      ledger = std::fopen((o.ledger + ".part").c_str(), "w");
      if (!ledger)
        throw RecordError(o.ledger + ".part: cannot write (" + std::strerror(errno) + ")");
      std::fprintf(ledger, "# hearth-replay of %s from %s (window steps %lld..%lld",
                   o.contacts.back().c_str(), o.state.c_str(), w.start, w.segments[0].stop);
      for (size_t s = 1; s < w.segments.size(); s++)
        std::fprintf(ledger, ", then %s", w.segments[s].path.c_str());
      std::fprintf(ledger, ")\n");
    }
    const std::string windows = w.segments.size() == 1
                                    ? std::string("a window")
                                    : std::to_string(w.segments.size()) + " windows in turn,";
    std::printf(
        "hearth-replay: %zu particles, %zu recorded updates played once, then %s of "
        "%zu updates (%lld steps) cyclically; from step %lld to %lld\n",
        w.header.particles.size(), w.cycle_begin, windows.c_str(), w.frames.size() - w.cycle_begin,
        window, replay.step(), o.until);
    std::fflush(stdout);
    const auto t0 = std::chrono::steady_clock::now();
    const auto wall = [&]() {
      return wall_before +
             std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    const long long first = replay.step();
    long long next_progress = first + progress_every;
    // checkpoints: at the first update at or after each multiple (they do not
    // cut merged runs: the replay is the same with or without them), and at
    // --until, unless it cut a merged run there that a longer replay would
    // play whole (off the dump and ledger steps)
    long long next_checkpoint = next_after(first, 0, o.checkpoint_every);
    const bool checkpoint_at_until =
        o.merge_updates == 1 ||
        (o.until % ledger_every == 0 && (o.dump_every == 0 || o.until % o.dump_every == 0));
    while (replay.step() < o.until) {
      const long long now = replay.step();
      // a merged run ends at or before the next step an output is due at
      const long long horizon = std::min(
          o.until, std::min(next_after(now, 0, o.dump_every), next_after(now, 0, ledger_every)));
      const long long s = replay.advance(horizon);
      if (o.dump_every > 0 && s % o.dump_every == 0) replay.write_dump(dumps, o.fix_id);
      const bool checkpoint_due =
          !o.checkpoint.empty() && (s >= next_checkpoint || (s >= o.until && checkpoint_at_until));
      // a row off the ledger's cadence (at --until) is not the checkpoint's: a
      // resumed run continues the ledger as if it had run through
      const bool off_cadence_row = s % ledger_every != 0 && s >= o.until;
      const long rows_before =
          checkpoint_due && off_cadence_row ? ledger_length(ledger, o.ledger) : -1;
      if (s % ledger_every == 0 || off_cadence_row)
        write_ledger_row(ledger, s, w.header.timestep, replay.mean_surface_temperature(),
                         replay.ledger());
      if (s >= next_progress || s >= o.until) {
        const double elapsed = wall() - wall_before;
        const double frac = double(s - first) / double(o.until - first);
        std::printf(
            "hearth-replay: step %lld (t = %.2f min), T_mean %.3f K, %.0f%%, "
            "elapsed %.1f s, left ~%.1f s\n",
            s, s * w.header.timestep / 60.0, replay.mean_surface_temperature(), 100.0 * frac,
            wall(), frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0);
        std::fflush(stdout);
        next_progress += progress_every;
      }
      if (checkpoint_due) {
        write_checkpoint(
            o.checkpoint,
            batch_head(definition, off_cadence_row ? rows_before : ledger_length(ledger, o.ledger),
                       wall()),
            replay);
        next_checkpoint = next_after(s, 0, o.checkpoint_every);
      }
    }
    if (std::fclose(ledger) != 0) throw RecordError(o.ledger + ".part: write failed");
    hearth::publish_part(o.ledger);
    std::printf("hearth-replay: reached step %lld, closure %.3g J of %.6g J stored, wall %.1f s\n",
                replay.step(), hearth::ledger_closure(replay.ledger()),
                replay.ledger().slot[hearth::EnergyLedger::STORED], wall());
  } catch (const RecordError &e) {
    std::fprintf(stderr, "hearth-replay: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
