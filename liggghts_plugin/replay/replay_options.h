// hearth-replay's command line: the options, their checks and the usage
// text (liggghts_plugin/replay/README.md documents every option).
#ifndef HEARTH_REPLAY_OPTIONS_H
#define HEARTH_REPLAY_OPTIONS_H

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace hearth_replay {

struct Options {
  std::vector<std::string> contacts;  // in time order; the last is the cycled window
  std::vector<std::string> windows;   // further windows (other realisations), cycled after it
  std::string state, out, ledger, fix_id = "heat";
  long long until = -1, dump_every = 0, ledger_every = 0, progress_every = 0;
  long long mix_seed = -1;  // >= 0: particles change places at each window start
  std::string match_state;  // non-empty: rank-matched places at each window start
  std::string match_on = "surface";
  bool stitch = false;
  double spread = 0.0;  // > 0: stochastic stitching, kernel width [diameters]
  long long seed = 1;
  long long cycle = 1;        // how many of the last --contacts files form the window
  long long window_end = -1;  // >= 0: the window ends at this recorded step (shorter)
  bool have_alpha = false, have_ambient = false, have_lambda_gas = false;
  double alpha_A = 0.0, T_ambient = 0.0, lambda_gas = 0.0;
  std::string conductance, pp;
  std::string loss_share;       // empty: as recorded
  double near_contact = -1.0;   // < 0: as recorded
  bool radial = false;          // a recording with cells played with the radial model
  long long cells = 0;          // > 0: a recording with cells played with this many cells
  long long cell_shells = 0;    // > 0: ... with cells in this many outer shells only
  long long merge_updates = 1;  // recorded updates played as one thermal step
  // eq. 7 flat (r_eff = 2 r) on the same mechanics: "yes" every wall and
  // facet group, "facets" the facet groups only (wall_facets); empty: as recorded
  std::string flat_walls;
  // a fed floor's recording: the feed (default: as recorded) and the log
  std::string feed_stream, discharge_log, join_log;
  double feed_temperature = -1.0;
  long long cycle_from = -1;  // >= 0: the cycle starts at or after this step
  long long period = 0;       // > 0: the cycle is a whole number of these [steps]
  // checkpoints (replay_checkpoint.h): written every checkpoint_every steps
  // and at --until; resume: continue from this one
  std::string checkpoint, resume;
  long long checkpoint_every = 0;
};

// The longest run of recorded updates --merge-updates plays as one step: at
// the recording's 100-step interval, 1000 updates are 3 s of the bed, the
// surface shell's own time scale (cases/validation/VALIDATION.md).
static const long long kMaxMergedUpdates = 1000;

static const char kUsage[] =
    "usage: hearth-replay --contacts FILE --state FILE --until STEP --out DIR [options]\n"
    "  --contacts FILE      PREFIX.contacts written by fix heat/shells ... record;\n"
    "                       repeat for consecutive recordings: all but the last are\n"
    "                       played once, the last (the window) cyclically\n"
    "  --cycle N            the last N --contacts files form the window (default 1)\n"
    "  --window-end STEP    the window ends at this recorded thermal update: the\n"
    "                       last --contacts file's frames after it are left out\n"
    "                       (a shorter window of the same mechanics; not with --window)\n"
    "  --window FILE        a further window: a recording of the same particles and\n"
    "                       model from another realisation of the bed, played after\n"
    "                       the window of --contacts; repeat for more, each cycle\n"
    "                       plays every window once in the order given (not with --match)\n"
    "  --state FILE         shell state to start from (PREFIX.start.state or .end.state)\n"
    "  --until STEP         last time step to reach (> the state's step)\n"
    "  --out DIR            dumps go to DIR/dump/particles.<step>.txt (created if missing)\n"
    "  --ledger FILE        ledger rows (default DIR/ledger.replay.txt)\n"
    "  --dump-every N       dump interval [steps] (0: none; default 0)\n"
    "  --ledger-every N     ledger interval [steps] (default: one row per window)\n"
    "  --merge-updates K    play runs of K recorded updates as one thermal step over\n"
    "                       their summed time, each contact's conductance averaged\n"
    "                       over the run; 1 <= K <= 1000, the radial model (default 1)\n"
    "  --fix-id ID          column names of the dump, f_ID_shells[k] (default heat)\n"
    "  --alpha-A W/K        bed-wide heat-loss parameter (default: as recorded)\n"
    "  --ambient K          ambient temperature of the loss term (default: as recorded)\n"
    "  --gas-conductivity W/(m K)   (default: as recorded)\n"
    "  --conductance total|solid|gas   (default: as recorded)\n"
    "  --pp on|off          particle-particle conduction (default: as recorded)\n"
    "  --loss-share all|exposed   alpha*A over every particle or over the exposed\n"
    "                       ones (default: as recorded); exposed needs a recording\n"
    "                       made with heat_loss_share exposed (it holds the exposure)\n"
    "  --flat-walls yes|facets   eq. 7 flat, r_eff = 2 r, at every wall (yes) or at\n"
    "                       the facet groups only (fix heat/walls wall_facets; default:\n"
    "                       each wall's and group's recorded curvature)\n"
    "  --radial yes         play a recording with cells by the radial model (its\n"
    "                       shells from the state's shell means; the same mechanics)\n"
    "  --cells N            play a recording with cells by N cells per shell instead\n"
    "                       (the same mechanics and shells with cells; N = 1, 2 or\n"
    "                       >= 4); the state's cells must be uniform over each shell\n"
    "                       (a case's start at t = 0), as they then regrid exactly\n"
    "  --cell-shells M      ... with cells in the outer M shells only, the inner ones\n"
    "                       one node each (1 <= M <= the recorded; the merged shells\n"
    "                       must be uniform, as for --cells)\n"
    "  --near-contact F     the near contacts' cutoff gap over the smaller radius, in\n"
    "                       [0, the recorded one] (0: touching contacts only; default:\n"
    "                       as recorded, fix heat/shells near_contact)\n"
    "  --mix SEED           at every window start (the first included), the particles take each "
    "other's\n"
    "                       recorded histories in a random permutation (seeded);\n"
    "                       default: each particle replays its own history\n"
    "  --match STATE        at every window start, the particle with the k-th highest\n"
    "                       surface temperature takes the history of the particle that\n"
    "                       had the k-th highest at the window's start: in STATE (a\n"
    "                       state file), or 'self': this replay's own state there (it\n"
    "                       must start at or before the window)\n"
    "  --match-on surface|mean   rank by surface or volume-mean temperature (surface)\n"
    "  --stitch yes         at every window start each particle continues along the\n"
    "                       recorded trajectory that starts nearest to where it is;\n"
    "                       with --match: nearest in place (diameters) and in\n"
    "                       temperature (standard deviations) together\n"
    "  --spread L           with --stitch: draw the assignment anew at every window\n"
    "                       start, slot i's particle taking slot j's history with weight\n"
    "                       exp(-d^2/(2 L^2)), d the end-to-start distance in diameters\n"
    "  --seed N             random seed of --spread (default 1)\n"
    "  --checkpoint FILE    write the replay's whole state to FILE (FILE.part, then\n"
    "                       renamed) at the first update at or after every multiple\n"
    "                       of --checkpoint-every and at --until\n"
    "  --checkpoint-every N checkpoint interval [steps], N >= 1 (needs --checkpoint)\n"
    "  --resume FILE        continue from that checkpoint, exactly: the same options\n"
    "                       but --until (at or after the checkpoint's step),\n"
    "                       --progress-every and the checkpoints'; the ledger file (and\n"
    "                       a fed floor's discharge and join logs) are cut back to the\n"
    "                       checkpoint and continued, later dumps are written again\n"
    "a fed floor's recording (particles join and leave; its window is cycled with\n"
    "the particles at its end moved to the nearest slots at its start):\n"
    "  --feed-temperature K the joining particles' temperature (default: as recorded)\n"
    "  --feed-stream FILE   the joining particles take the states of another floor's\n"
    "                       discharge log in its order (default: as recorded)\n"
    "  --discharge-log FILE each particle once, when its recorded history fell below\n"
    "                       the discharge height (default DIR/discharge_log.txt)\n"
    "  --join-log FILE      each joining particle once: step, tag and the row of\n"
    "                       --feed-stream it took (0: at the feed temperature), which\n"
    "                       follows a particle from floor to floor (default\n"
    "                       DIR/join_log.txt)\n"
    "  --cycle-from STEP    the cycle (the last recording's longest stretch between\n"
    "                       two updates holding alike particles) starts at or after\n"
    "                       STEP (default: anywhere in the last recording)\n"
    "  --period STEPS       the cycle is a whole number of STEPS long (the arm's\n"
    "                       revolution: the arm is back where it was; default: any)\n";

[[noreturn]] inline void usage_error(const std::string &what) {
  std::fprintf(stderr, "hearth-replay: error: %s\n%s", what.c_str(), kUsage);
  std::exit(2);
}

inline double number(const char *option, const char *text, double lo, const char *range) {
  char *end = NULL;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (errno || end == text || *end || !(v >= lo))
    usage_error(std::string(option) + " must be " + range + ", got '" + text + "'");
  return v;
}

inline long long steps(const char *option, const char *text, long long lo) {
  char *end = NULL;
  errno = 0;
  const long long v = std::strtoll(text, &end, 10);
  if (errno || end == text || *end || v < lo)
    usage_error(std::string(option) + " must be an integer >= " + std::to_string(lo) +
                " (time steps), got '" + text + "'");
  return v;
}

inline Options parse(int argc, char **argv) {
  Options o;
  for (int i = 1; i < argc; i++) {
    const std::string key = argv[i];
    if (key == "--help" || key == "-h") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    }
    if (i + 1 >= argc) usage_error(key + " needs a value");
    const char *v = argv[++i];
    if (key == "--contacts")
      o.contacts.push_back(v);
    else if (key == "--window")
      o.windows.push_back(v);
    else if (key == "--state")
      o.state = v;
    else if (key == "--out")
      o.out = v;
    else if (key == "--ledger")
      o.ledger = v;
    else if (key == "--fix-id")
      o.fix_id = v;
    else if (key == "--until")
      o.until = steps("--until", v, 1);
    else if (key == "--dump-every")
      o.dump_every = steps("--dump-every", v, 0);
    else if (key == "--ledger-every")
      o.ledger_every = steps("--ledger-every", v, 1);
    else if (key == "--progress-every")
      o.progress_every = steps("--progress-every", v, 1);
    else if (key == "--mix")
      o.mix_seed = steps("--mix", v, 0);
    else if (key == "--cycle")
      o.cycle = steps("--cycle", v, 1);
    else if (key == "--window-end")
      o.window_end = steps("--window-end", v, 1);
    else if (key == "--merge-updates") {
      char *end = NULL;
      errno = 0;
      o.merge_updates = std::strtoll(v, &end, 10);
      if (errno || end == v || *end || o.merge_updates < 1 || o.merge_updates > kMaxMergedUpdates)
        usage_error("--merge-updates must be an integer from 1 to " +
                    std::to_string(kMaxMergedUpdates) + " (recorded updates), got '" + v + "'");
    } else if (key == "--match")
      o.match_state = v;
    else if (key == "--spread") {
      char *end = NULL;
      o.spread = std::strtod(v, &end);
      if (!end || *end || !(o.spread > 0.0) || o.spread > 100.0)
        usage_error(std::string("--spread must be a width in diameters in (0, 100], got '") + v +
                    "'");
    } else if (key == "--seed")
      o.seed = steps("--seed", v, 0);
    else if (key == "--stitch") {
      if (std::string(v) != "yes") usage_error(std::string("--stitch takes yes, got '") + v + "'");
      o.stitch = true;
    } else if (key == "--match-on") {
      o.match_on = v;
      if (o.match_on != "surface" && o.match_on != "mean")
        usage_error(std::string("--match-on must be surface or mean, got '") + v + "'");
    } else if (key == "--alpha-A") {
      o.alpha_A = number("--alpha-A", v, 0.0, "a bed-wide alpha*A >= 0 W/K");
      o.have_alpha = true;
    } else if (key == "--ambient") {
      o.T_ambient = number("--ambient", v, 1e-300, "a temperature > 0 K");
      o.have_ambient = true;
    } else if (key == "--gas-conductivity") {
      o.lambda_gas = number("--gas-conductivity", v, 0.0, "a conductivity >= 0 W/(m K)");
      o.have_lambda_gas = true;
    } else if (key == "--conductance") {
      o.conductance = v;
      if (o.conductance != "total" && o.conductance != "solid" && o.conductance != "gas")
        usage_error(std::string("--conductance must be total, solid or gas, got '") + v + "'");
    } else if (key == "--pp") {
      o.pp = v;
      if (o.pp != "on" && o.pp != "off")
        usage_error(std::string("--pp must be on or off, got '") + v + "'");
    } else if (key == "--loss-share") {
      o.loss_share = v;
      if (o.loss_share != "all" && o.loss_share != "exposed")
        usage_error(std::string("--loss-share must be all or exposed, got '") + v + "'");
    } else if (key == "--radial") {
      if (std::string(v) != "yes") usage_error(std::string("--radial takes yes, got '") + v + "'");
      o.radial = true;
    } else if (key == "--cells") {
      o.cells = steps("--cells", v, 1);
    } else if (key == "--cell-shells") {
      o.cell_shells = steps("--cell-shells", v, 1);
    } else if (key == "--near-contact") {
      o.near_contact = number("--near-contact", v, 0.0, "a cutoff gap over the radius >= 0");
    } else if (key == "--flat-walls") {
      if (std::string(v) != "yes" && std::string(v) != "facets")
        usage_error(std::string("--flat-walls takes yes or facets, got '") + v + "'");
      o.flat_walls = v;
    } else if (key == "--feed-temperature") {
      o.feed_temperature = number("--feed-temperature", v, 1e-300, "a temperature > 0 K");
    } else if (key == "--feed-stream") {
      o.feed_stream = v;
    } else if (key == "--discharge-log") {
      o.discharge_log = v;
    } else if (key == "--join-log") {
      o.join_log = v;
    } else if (key == "--cycle-from") {
      o.cycle_from = steps("--cycle-from", v, 0);
    } else if (key == "--period") {
      o.period = steps("--period", v, 1);
    } else if (key == "--checkpoint") {
      o.checkpoint = v;
    } else if (key == "--checkpoint-every") {
      o.checkpoint_every = steps("--checkpoint-every", v, 1);
    } else if (key == "--resume") {
      o.resume = v;
    } else {
      usage_error("unknown option '" + key + "'");
    }
  }
  if (o.contacts.empty()) usage_error("--contacts is required");
  if (o.state.empty()) usage_error("--state is required");
  if (o.out.empty()) usage_error("--out is required");
  if (o.until < 0) usage_error("--until is required");
  if (o.ledger.empty()) o.ledger = o.out + "/ledger.replay.txt";
  if (o.mix_seed >= 0 && (!o.match_state.empty() || o.stitch))
    usage_error("--mix excludes --match and --stitch");
  if (!o.windows.empty() && !o.match_state.empty())
    usage_error(
        "--match ranks by the temperatures at the window's start, which only the "
        "replay's own window has: it excludes --window");
  if (o.window_end >= 0 && !o.windows.empty())
    usage_error("--window-end shortens the window of --contacts only: it excludes --window");
  if (o.checkpoint_every > 0 && o.checkpoint.empty())
    usage_error("--checkpoint-every needs --checkpoint FILE (where to write them)");
  if (!o.checkpoint.empty() && o.checkpoint_every == 0)
    usage_error("--checkpoint needs --checkpoint-every N (steps between checkpoints)");
  if (o.spread > 0.0 && (!o.stitch || !o.match_state.empty()))
    usage_error("--spread needs --stitch yes and excludes --match");
  return o;
}

}  // namespace hearth_replay

#endif
