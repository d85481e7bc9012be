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
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "hearth_assignment.h"
#include "hearth_record.h"
#include "hearth_thermal_step.h"

namespace {

using hearth::RecordError;

struct Options {
  std::vector<std::string> contacts;  // in time order; the last is the cycled window
  std::string state, out, ledger, fix_id = "heat";
  long long until = -1, dump_every = 0, ledger_every = 0, progress_every = 0;
  long long mix_seed = -1;  // >= 0: particles change places at each window start
  std::string match_state;  // non-empty: rank-matched places at each window start
  std::string match_on = "surface";
  bool stitch = false;
  double spread = 0.0;      // > 0: stochastic stitching, kernel width [diameters]
  long long seed = 1;
  long long cycle = 1;      // how many of the last --contacts files form the window
  bool have_alpha = false, have_ambient = false, have_lambda_gas = false;
  double alpha_A = 0.0, T_ambient = 0.0, lambda_gas = 0.0;
  std::string conductance, pp;
};

const char kUsage[] =
    "usage: hearth-replay --contacts FILE --state FILE --until STEP --out DIR [options]\n"
    "  --contacts FILE      PREFIX.contacts written by fix heat/shells ... record;\n"
    "                       repeat for consecutive recordings: all but the last are\n"
    "                       played once, the last (the window) cyclically\n"
    "  --cycle N            the last N --contacts files form the window (default 1)\n"
    "  --state FILE         shell state to start from (PREFIX.start.state or .end.state)\n"
    "  --until STEP         last time step to reach (> the state's step)\n"
    "  --out DIR            dumps go to DIR/dump/particles.<step>.txt\n"
    "  --ledger FILE        ledger rows (default DIR/ledger.replay.txt)\n"
    "  --dump-every N       dump interval [steps] (0: none; default 0)\n"
    "  --ledger-every N     ledger interval [steps] (default: one row per window)\n"
    "  --fix-id ID          column names of the dump, f_ID_shells[k] (default heat)\n"
    "  --alpha-A W/K        bed-wide heat-loss parameter (default: as recorded)\n"
    "  --ambient K          ambient temperature of the loss term (default: as recorded)\n"
    "  --gas-conductivity W/(m K)   (default: as recorded)\n"
    "  --conductance total|solid|gas   (default: as recorded)\n"
    "  --pp on|off          particle-particle conduction (default: as recorded)\n"
    "  --mix SEED           at every window start (the first included), the particles take each other's\n"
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
    "  --seed N             random seed of --spread (default 1)\n";

[[noreturn]] void usage_error(const std::string &what) {
  std::fprintf(stderr, "hearth-replay: error: %s\n%s", what.c_str(), kUsage);
  std::exit(2);
}

double number(const char *option, const char *text, double lo, const char *range) {
  char *end = NULL;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (errno || end == text || *end || !(v >= lo))
    usage_error(std::string(option) + " must be " + range + ", got '" + text + "'");
  return v;
}

long long steps(const char *option, const char *text, long long lo) {
  char *end = NULL;
  errno = 0;
  const long long v = std::strtoll(text, &end, 10);
  if (errno || end == text || *end || v < lo)
    usage_error(std::string(option) + " must be an integer >= " + std::to_string(lo) +
                " (time steps), got '" + text + "'");
  return v;
}

Options parse(int argc, char **argv) {
  Options o;
  for (int i = 1; i < argc; i++) {
    const std::string key = argv[i];
    if (key == "--help" || key == "-h") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    }
    if (i + 1 >= argc) usage_error(key + " needs a value");
    const char *v = argv[++i];
    if (key == "--contacts") o.contacts.push_back(v);
    else if (key == "--state") o.state = v;
    else if (key == "--out") o.out = v;
    else if (key == "--ledger") o.ledger = v;
    else if (key == "--fix-id") o.fix_id = v;
    else if (key == "--until") o.until = steps("--until", v, 1);
    else if (key == "--dump-every") o.dump_every = steps("--dump-every", v, 0);
    else if (key == "--ledger-every") o.ledger_every = steps("--ledger-every", v, 1);
    else if (key == "--progress-every") o.progress_every = steps("--progress-every", v, 1);
    else if (key == "--mix") o.mix_seed = steps("--mix", v, 0);
    else if (key == "--cycle") o.cycle = steps("--cycle", v, 1);
    else if (key == "--match") o.match_state = v;
    else if (key == "--spread") {
      char *end = NULL;
      o.spread = std::strtod(v, &end);
      if (!end || *end || !(o.spread > 0.0) || o.spread > 100.0)
        usage_error(std::string("--spread must be a width in diameters in (0, 100], got '") + v + "'");
    }
    else if (key == "--seed") o.seed = steps("--seed", v, 0);
    else if (key == "--stitch") {
      if (std::string(v) != "yes") usage_error(std::string("--stitch takes yes, got '") + v + "'");
      o.stitch = true;
    }
    else if (key == "--match-on") {
      o.match_on = v;
      if (o.match_on != "surface" && o.match_on != "mean")
        usage_error(std::string("--match-on must be surface or mean, got '") + v + "'");
    }
    else if (key == "--alpha-A") {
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
  if (o.spread > 0.0 && (!o.stitch || !o.match_state.empty()))
    usage_error("--spread needs --stitch yes and excludes --match");
  return o;
}

// ------------------------------------------------------------------ replay

struct Window {
  hearth::ContactsHeader header;
  std::vector<hearth::ContactFrame> frames;  // prefix (played once), then the window
  size_t cycle_begin;                        // index of the window's first frame
  long long first;                           // step before the first frame
  long long start, end;                      // the window (cycled) covers (start, end]
};

// Consecutive recordings of the same particles; the last one is the window.
Window read_window(const std::vector<std::string> &paths, size_t cycled) {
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
    while (hearth::read_frame(f, natoms, fr)) {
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

class Replay {
 public:
  Replay(const Window &w, const hearth::ThermalModel &model, const hearth::ShellState &s)
      : w_(w), m_(model), n_(model.nshells), nwall_(static_cast<int>(model.walls.size())),
        ledger_(nwall_) {
    const std::vector<hearth::RecordedParticle> &P = w.header.particles;
    if (s.nshells != n_)
      throw RecordError("state has " + std::to_string(s.nshells) + " shells, the recording " +
                        std::to_string(n_));
    if (s.nwall != nwall_)
      throw RecordError("state has " + std::to_string(s.nwall) + " walls, the recording " +
                        std::to_string(nwall_));
    if (s.tags.size() != P.size())
      throw RecordError("state has " + std::to_string(s.tags.size()) +
                        " particles, the recording " + std::to_string(P.size()));
    int32_t max_tag = 0;
    for (size_t i = 0; i < P.size(); i++) {
      if (P[i].tag != s.tags[i])
        throw RecordError("state and recording hold different particles (tag " +
                          std::to_string(s.tags[i]) + " vs " + std::to_string(P[i].tag) + ")");
      max_tag = std::max(max_tag, P[i].tag);
    }
    index_.assign(max_tag + 1, -1);
    for (size_t i = 0; i < P.size(); i++) index_[P[i].tag] = static_cast<int>(i);
    T_ = s.T;
    ledger_.assign(s.ledger.data(), nwall_);
    step_ = s.step;
    if (step_ < w.first)
      throw RecordError("state step " + std::to_string(step_) + " is before the recordings (from " +
                        std::to_string(w.first) + ")");
    if (step_ < w.start) {                      // inside the prefix: play it on
      next_ = 0;
      while (next_ < w.cycle_begin && w.frames[next_].step <= step_) next_++;
      if ((next_ == 0 ? w.first : w.frames[next_ - 1].step) != step_)
        throw RecordError("state step " + std::to_string(step_) +
                          " falls between two recorded thermal updates");
    } else {
      const long long W = w.end - w.start;
      const long long phase = (step_ - w.start) % W;
      next_ = w.cycle_begin;
      while (next_ < w.frames.size() && w.frames[next_].step - w.start <= phase) next_++;
      if (next_ == w.frames.size()) next_ = w.cycle_begin;
      const long long at = next_ == w.cycle_begin ? w.end : w.frames[next_ - 1].step;
      if (phase != 0 && at - w.start != phase)
        throw RecordError("state step " + std::to_string(step_) +
                          " falls between two recorded thermal updates");
    }
    last_positions_ = &w.frames.back();
    for (size_t k = next_; k-- > 0;)            // the latest positions up to the state
      if (!w.frames[k].x.empty()) {
        last_positions_ = &w.frames[k];
        break;
      }
    tag_in_slot_.resize(P.size());
    for (size_t i = 0; i < P.size(); i++) tag_in_slot_[i] = P[i].tag;
    flows_.assign(P.size() * hearth::flow_columns(nwall_), 0.0);
    g_.assign(2 * nwall_, 0.0);
    // The thermal parameters are fixed for the whole replay: each particle's
    // shell properties and each recorded contact's conductance once.
    shells_.resize(P.size());
    for (size_t i = 0; i < P.size(); i++)
      hearth::shell_properties(m_, P[i].type, P[i].radius, P[i].mass, shells_[i]);
    work_.resize(n_);
    wall_h_.resize(w.frames.size());
    pair_h_.resize(w.frames.size());
    for (size_t f = 0; f < w.frames.size(); f++) {
      const hearth::ContactFrame &fr = w.frames[f];
      for (size_t k = 0; k < fr.walls.size(); k++) {
        const hearth::WallContactEntry &c = fr.walls[k];
        if (c.wall < 0 || c.wall >= nwall_) throw RecordError("wall index out of range");
        const hearth::RecordedParticle &q = P[lookup(c.tag)];
        wall_h_[f].push_back(m_.wall_contact(q.type, q.radius, c.wall, c.F_n));
      }
      if (!m_.particle_particle) continue;
      for (size_t k = 0; k < fr.pairs.size(); k++) {
        const hearth::PairContactEntry &e = fr.pairs[k];
        const hearth::RecordedParticle &a = P[lookup(e.tag_i)], &b = P[lookup(e.tag_j)];
        pair_h_[f].push_back(m_.pair_contact(a.type, b.type, a.radius, b.radius, e.F_n));
      }
    }
  }

  long long step() const { return step_; }

  // Particles change places: the one replaying slot i's history moves to
  // slot perm[i] for the next window (all particles must be alike).
  void check_alike(const char *option) const {
    const std::vector<hearth::RecordedParticle> &P = w_.header.particles;
    for (size_t i = 1; i < P.size(); i++)
      if (P[i].type != P[0].type || P[i].radius != P[0].radius || P[i].mass != P[0].mass)
        throw RecordError(std::string(option) + " needs particles of one type, radius and mass");
  }

  void enable_mixing(unsigned long long seed) {
    check_alike("--mix");
    rng_.seed(seed);
    mixing_ = true;
  }

  // After the enable_* calls: a replay that starts at a window's end
  // re-assigns the particles before its first cycle.
  void begin() {
    if (at_cycle_start() && (mixing_ || matching_ || stitching_)) permute();
  }

  // Stitching: at every window start the particle in slot i continues as
  // the slot whose recorded trajectory starts nearest to where slot i ends
  // (the arm is back where it was): one fixed assignment, least total
  // squared distance between the window's last and first positions.  With
  // spread L > 0 [diameters] a new assignment is drawn at every window start
  // instead, slot j following slot i with weight exp(-d_ij^2 / (2 L^2)).
  void enable_stitching(double spread, unsigned long long seed) {
    spread_ = spread;
    rng_.seed(seed);
    check_alike("--stitch");
    const hearth::ContactFrame &last = w_.frames.back();
    const hearth::ContactFrame *first = NULL;
    for (size_t k = w_.cycle_begin; k < w_.frames.size() && !first; k++)
      if (!w_.frames[k].x.empty()) first = &w_.frames[k];
    if (first == &last)
      throw RecordError("--stitch needs positions early in the window (record_positions)");
    const size_t N = tag_in_slot_.size();
    std::vector<double> cost(N * N);
    for (size_t i = 0; i < N; i++)
      for (size_t j = 0; j < N; j++) {
        double d2 = 0.0;
        for (int c = 0; c < 3; c++) {
          const double d = last.x[3 * i + c] - first->x[3 * j + c];
          d2 += d * d;
        }
        const double d = 2.0 * w_.header.particles[j].radius;  // one diameter
        cost[i * N + j] = d2 / (d * d);
      }
    stitch_cost_ = cost;
    stitch_ = hearth::min_cost_assignment(cost, N);
    stitching_ = true;
  }

  // At the end of a cycle (the window begins again with the next update)?
  // Not at the window's own start: there the recorded histories continue.
  bool at_cycle_start() const { return next_ == w_.cycle_begin && step_ > w_.start; }

  // Rank matching: slots ordered by their surface temperature at the
  // window's start, from `start` (a state of the same particles) or, if
  // NULL, from this replay's own state when it is there.
  void enable_matching(const hearth::ShellState *start) {
    const size_t N = tag_in_slot_.size();
    check_alike("--match");
    matching_ = true;
    if (!start) {
      if (step_ > w_.start)
        throw RecordError("--match self: the replay starts at step " + std::to_string(step_) +
                          ", after the window's start " + std::to_string(w_.start) +
                          "; give the state file of the window's start");
      if (step_ == w_.start) rank_slots(T_);  // else: when the prefix reaches it
      return;
    }
    if (start->tags.size() != N || start->nshells != n_)
      throw RecordError("--match: the state does not belong to this recording");
    rank_slots(start->T);
  }
  const hearth::EnergyLedger &ledger() const { return ledger_; }

  // One recorded thermal update; returns the step reached.
  long long advance() {
    const hearth::ContactFrame &fr = w_.frames[next_];
    const long long prev = next_ == 0 ? w_.first
                           : next_ == w_.cycle_begin ? w_.start : w_.frames[next_ - 1].step;
    const double dt = fr.dt;
    const std::vector<hearth::RecordedParticle> &P = w_.header.particles;
    const size_t N = P.size();
    q_solid_.assign(N, 0.0);
    q_gas_.assign(N, 0.0);
    n_pp_.assign(N, 0);
    if (m_.particle_particle) {
      double gross = 0.0;
      const std::vector<hearth::ContactConductance> &H = pair_h_[next_];
      for (size_t k = 0; k < fr.pairs.size(); k++) {
        const hearth::PairContactEntry &e = fr.pairs[k];
        const int i = lookup(e.tag_i), j = lookup(e.tag_j);
        const hearth::ContactConductance &h = H[k];
        const double dT = T_[j * n_ + n_ - 1] - T_[i * n_ + n_ - 1];
        q_solid_[i] += h.solid * dT;
        q_gas_[i] += h.gas * dT;
        q_solid_[j] -= h.solid * dT;
        q_gas_[j] -= h.gas * dT;
        n_pp_[i]++;
        n_pp_[j]++;
        gross += std::fabs(h.total() * dT) * dt;
      }
      ledger_.slot[hearth::EnergyLedger::PP_GROSS] += gross;
    }
    const double g_loss = m_.loss_conductance(static_cast<long>(N));
    double *g_solid = g_.data(), *g_gas = g_.data() + nwall_;
    const int cols = hearth::flow_columns(nwall_);
    const std::vector<hearth::ContactConductance> &H = wall_h_[next_];
    size_t e = 0;
    for (size_t i = 0; i < N; i++) {
      for (int w = 0; w < nwall_; w++) g_solid[w] = g_gas[w] = 0.0;
      int nwc = 0;
      for (; e < fr.walls.size() && fr.walls[e].tag == P[i].tag; e++) {
        const int wall = fr.walls[e].wall;
        g_solid[wall] += H[e].solid;
        g_gas[wall] += H[e].gas;
        nwc++;
      }
      hearth::particle_update(m_, dt, shells_[i], g_solid, g_gas, q_solid_[i], q_gas_[i], g_loss,
                              nwc, n_pp_[i], &T_[i * n_], &flows_[i * cols], ledger_,
                              work_.data());
    }
    if (e != fr.walls.size())
      throw RecordError("wall contacts of a particle not in the recording (frame at step " +
                        std::to_string(fr.step) + ")");
    if (!fr.x.empty()) last_positions_ = &fr;
    step_ += fr.step - prev;
    next_++;
    if (next_ == w_.cycle_begin && matching_ && slot_rank_order_.empty()) {
      rank_slots(T_);                        // the prefix reached the window: --match self
    } else if (next_ == w_.frames.size()) {
      next_ = w_.cycle_begin;
      if (mixing_ || matching_ || stitching_) permute();
    }
    return step_;
  }

  double mean_surface_temperature() const {
    double sum = 0.0;
    const size_t N = w_.header.particles.size();
    for (size_t i = 0; i < N; i++) sum += T_[i * n_ + n_ - 1];
    return sum / static_cast<double>(N);
  }

  // LIGGGHTS `dump custom` layout of cases/hearth/in.hearth.
  void write_dump(const std::string &dir, const std::string &fix_id) const {
    const std::string path = dir + "/particles." + std::to_string(step_) + ".txt";
    const std::string part = path + ".part";
    FILE *fp = std::fopen(part.c_str(), "w");
    if (!fp) throw RecordError(part + ": cannot write (" + std::strerror(errno) + ")");
    const std::vector<hearth::RecordedParticle> &P = w_.header.particles;
    const std::vector<double> &x = last_positions_->x;
    std::fprintf(fp, "ITEM: TIMESTEP\n%lld\nITEM: NUMBER OF ATOMS\n%zu\n", step_, P.size());
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (size_t i = 0; i < P.size(); i++)
      for (int d = 0; d < 3; d++) {
        lo[d] = std::min(lo[d], x[3 * i + d] - P[i].radius);
        hi[d] = std::max(hi[d], x[3 * i + d] + P[i].radius);
      }
    std::fprintf(fp, "ITEM: BOX BOUNDS ff ff ff\n");
    for (int d = 0; d < 3; d++) std::fprintf(fp, "%.9g %.9g\n", lo[d], hi[d]);
    std::fprintf(fp, "ITEM: ATOMS id type x y z radius f_Temp");
    for (int k = 1; k <= n_; k++) std::fprintf(fp, " f_%s_shells[%d]", fix_id.c_str(), k);
    const int cols = hearth::flow_columns(nwall_);
    std::vector<int> flow_cols;  // 1-based: floor H_c, H_g, then pp, loss, counts
    flow_cols.push_back(1);
    flow_cols.push_back(2);
    for (int c = 2 * nwall_ + 1; c <= cols; c++) flow_cols.push_back(c);
    for (size_t c = 0; c < flow_cols.size(); c++)
      std::fprintf(fp, " f_%s_flows[%d]", fix_id.c_str(), flow_cols[c]);
    std::fprintf(fp, "\n");
    for (size_t i = 0; i < P.size(); i++) {
      const double *T = &T_[i * n_];
      std::fprintf(fp, "%d %d %.12g %.12g %.12g %.9g %.15g", tag_in_slot_[i], P[i].type, x[3 * i],
                   x[3 * i + 1], x[3 * i + 2], P[i].radius, T[n_ - 1]);
      for (int k = 0; k < n_; k++) std::fprintf(fp, " %.15g", T[k]);
      for (size_t c = 0; c < flow_cols.size(); c++)
        std::fprintf(fp, " %.9g", flows_[i * cols + flow_cols[c] - 1]);
      std::fprintf(fp, "\n");
    }
    if (std::fclose(fp) != 0) throw RecordError(part + ": write failed");
    if (std::rename(part.c_str(), path.c_str()) != 0)
      throw RecordError(path + ": cannot rename from " + part);
  }

 public:
  // What --match ranks by: the surface temperature, or the heat content
  // (volume-mean temperature; shell capacities are volume fractions).
  enum MatchKey { SURFACE, MEAN };
  void set_match_key(MatchKey k) { match_key_ = k; }

 private:
  std::vector<double> rank_keys(const std::vector<double> &T) const {
    const size_t N = T.size() / n_;
    std::vector<double> key(N);
    for (size_t i = 0; i < N; i++) {
      if (match_key_ == SURFACE) {
        key[i] = T[i * n_ + n_ - 1];
      } else {
        double sum = 0.0;
        for (int k = 0; k < n_; k++) sum += hearth::shell_volume_fraction(k, n_) * T[i * n_ + k];
        key[i] = sum;
      }
    }
    return key;
  }

  // Keys standardised to mean 0, standard deviation 1 (all equal: 0).
  static std::vector<double> standardised(std::vector<double> key) {
    double mean = 0.0, var = 0.0;
    for (size_t i = 0; i < key.size(); i++) mean += key[i];
    mean /= key.size();
    for (size_t i = 0; i < key.size(); i++) var += (key[i] - mean) * (key[i] - mean);
    const double sd = std::sqrt(var / key.size());
    for (size_t i = 0; i < key.size(); i++) key[i] = sd > 0.0 ? (key[i] - mean) / sd : 0.0;
    return key;
  }

  void rank_slots(const std::vector<double> &T) {
    const size_t N = tag_in_slot_.size();
    slot_rank_order_.resize(N);
    for (size_t i = 0; i < N; i++) slot_rank_order_[i] = i;
    const std::vector<double> key = rank_keys(T);
    slot_start_z_ = standardised(key);
    std::stable_sort(slot_rank_order_.begin(), slot_rank_order_.end(),
                     [&](size_t a, size_t b) { return key[a] > key[b]; });
  }

  // The particle now in slot i moves to slot perm[i]: random (--mix) or by
  // surface-temperature rank (--match).
  void permute() {
    const size_t N = tag_in_slot_.size();
    std::vector<size_t> perm(N);
    for (size_t i = 0; i < N; i++) perm[i] = i;
    if (mixing_) {
      std::shuffle(perm.begin(), perm.end(), rng_);
    } else if (stitching_ && matching_) {
      // where it is and how hot it is (standardised), one diameter ~ one sigma
      const std::vector<double> z = standardised(rank_keys(T_));
      std::vector<double> cost(stitch_cost_);
      for (size_t i = 0; i < N; i++)
        for (size_t j = 0; j < N; j++) {
          const double dz = z[i] - slot_start_z_[j];
          cost[i * N + j] += dz * dz;
        }
      perm = hearth::min_cost_assignment(cost, N);
    } else if (stitching_ && spread_ > 0.0) {
      // perturb-and-MAP: a sample of P(i -> j) ~ exp(-d_ij^2 / (2 L^2)) among permutations
      std::vector<double> cost(stitch_cost_);
      std::uniform_real_distribution<double> U(1e-300, 1.0);
      const double s = 0.5 / (spread_ * spread_);
      for (size_t k = 0; k < cost.size(); k++) cost[k] = s * cost[k] + std::log(-std::log(U(rng_)));
      perm = hearth::min_cost_assignment(cost, N);
    } else if (stitching_) {
      perm = stitch_;
    } else {
      std::vector<size_t> by_T(N);
      for (size_t i = 0; i < N; i++) by_T[i] = i;
      const std::vector<double> key = rank_keys(T_);
      std::stable_sort(by_T.begin(), by_T.end(),
                       [&](size_t a, size_t b) { return key[a] > key[b]; });
      for (size_t r = 0; r < N; r++) perm[by_T[r]] = slot_rank_order_[r];
    }
    std::vector<double> T(T_.size());
    std::vector<int32_t> tags(N);
    for (size_t i = 0; i < N; i++) {
      std::copy(&T_[i * n_], &T_[i * n_] + n_, &T[perm[i] * n_]);
      tags[perm[i]] = tag_in_slot_[i];
    }
    T_.swap(T);
    tag_in_slot_.swap(tags);
  }

  int lookup(int32_t tag) const {
    if (tag < 0 || tag >= static_cast<int32_t>(index_.size()) || index_[tag] < 0)
      throw RecordError("contact names particle " + std::to_string(tag) +
                        ", which is not in the recording");
    return index_[tag];
  }

  const Window &w_;
  const hearth::ThermalModel m_;
  const int n_, nwall_;
  hearth::EnergyLedger ledger_;
  std::vector<int> index_;
  std::vector<double> T_, flows_, g_, q_solid_, q_gas_;
  std::vector<int> n_pp_;
  std::vector<hearth::ShellProperties> shells_;                  // per slot
  std::vector<double> work_;
  std::vector<std::vector<hearth::ContactConductance> > wall_h_;  // per frame, per entry
  std::vector<std::vector<hearth::ContactConductance> > pair_h_;
  long long step_;
  size_t next_;
  const hearth::ContactFrame *last_positions_;
  std::vector<int32_t> tag_in_slot_;  // which particle replays slot i's history
  bool mixing_ = false, matching_ = false, stitching_ = false;
  double spread_ = 0.0;               // stochastic stitching's kernel width [diameters]
  std::vector<size_t> stitch_;
  std::vector<double> stitch_cost_;   // (distance / diameter)^2, slot end -> slot start
  std::vector<double> slot_start_z_;  // standardised match keys at the window's start
  MatchKey match_key_ = SURFACE;
  std::vector<size_t> slot_rank_order_;  // slots by recorded start temperature, hottest first
  std::mt19937_64 rng_;
};

// A row of the deck's ledger (fix ave/time: step, t_min, mean T, vector).
void write_ledger_row(FILE *fp, long long step, double timestep, double T_mean,
                      const hearth::EnergyLedger &L) {
  typedef hearth::EnergyLedger E;
  std::fprintf(fp, "%lld %.10g %.15g", step, step * timestep / 60.0, T_mean);
  for (size_t w = 0; w < L.wall.size(); w++) std::fprintf(fp, " %.15g", L.wall[w]);
  const double v[7] = {L.slot[E::WALL_SOLID], L.slot[E::WALL_GAS], L.slot[E::LOSS],
                       L.slot[E::PP_NET],     L.slot[E::STORED],   hearth::ledger_closure(L),
                       L.slot[E::PP_GROSS]};
  for (int k = 0; k < 7; k++) std::fprintf(fp, " %.15g", v[k]);
  std::fprintf(fp, "\n");
}

}  // namespace

int main(int argc, char **argv) {
  const Options o = parse(argc, argv);
  try {
    const Window w = read_window(o.contacts, static_cast<size_t>(o.cycle));
    const hearth::ShellState state = hearth::read_state(o.state);
    hearth::ThermalModel model = w.header.model;
    if (o.have_alpha) model.alpha_A = o.alpha_A;
    if (o.have_ambient) model.T_ambient = o.T_ambient;
    if (o.have_lambda_gas) model.lambda_gas = o.lambda_gas;
    if (!o.conductance.empty()) {
      model.use_solid = o.conductance != "gas";
      model.use_gas = o.conductance != "solid";
    }
    if (!o.pp.empty()) model.particle_particle = o.pp == "on";
    if (model.alpha_A > 0.0 && !(model.T_ambient > 0.0))
      usage_error("a loss term (alpha*A > 0) needs --ambient K (the recording has none)");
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
    const long long window = w.end - w.start;
    const long long ledger_every = o.ledger_every > 0 ? o.ledger_every : window;
    const long long progress_every = o.progress_every > 0 ? o.progress_every : window;
    const std::string dumps = o.out + "/dump";
    FILE *ledger = std::fopen((o.ledger + ".part").c_str(), "w");
    if (!ledger) throw RecordError(o.ledger + ".part: cannot write");
    std::fprintf(ledger, "# hearth-replay of %s from %s (window steps %lld..%lld)\n",
                 o.contacts.back().c_str(), o.state.c_str(), w.start, w.end);
    std::printf("hearth-replay: %zu particles, %zu recorded updates played once, then a window "
                "of %zu (%lld steps) cyclically; from step %lld to %lld\n",
                w.header.particles.size(), w.cycle_begin, w.frames.size() - w.cycle_begin,
                window, static_cast<long long>(state.step), o.until);
    std::fflush(stdout);
    const auto t0 = std::chrono::steady_clock::now();
    const long long first = state.step;
    long long next_progress = first + progress_every;
    while (replay.step() < o.until) {
      const long long s = replay.advance();
      if (o.dump_every > 0 && s % o.dump_every == 0) replay.write_dump(dumps, o.fix_id);
      if (s % ledger_every == 0 || s >= o.until)
        write_ledger_row(ledger, s, w.header.timestep, replay.mean_surface_temperature(),
                         replay.ledger());
      if (s >= next_progress || s >= o.until) {
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double frac = double(s - first) / double(o.until - first);
        std::printf("hearth-replay: step %lld (t = %.2f min), T_mean %.3f K, %.0f%%, "
                    "elapsed %.1f s, left ~%.1f s\n",
                    s, s * w.header.timestep / 60.0, replay.mean_surface_temperature(),
                    100.0 * frac, elapsed, frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0);
        std::fflush(stdout);
        next_progress += progress_every;
      }
    }
    if (std::fclose(ledger) != 0) throw RecordError(o.ledger + ".part: write failed");
    if (std::rename((o.ledger + ".part").c_str(), o.ledger.c_str()) != 0)
      throw RecordError(o.ledger + ": cannot rename from .part");
    std::printf("hearth-replay: reached step %lld, closure %.3g J of %.6g J stored\n",
                replay.step(), hearth::ledger_closure(replay.ledger()),
                replay.ledger().slot[hearth::EnergyLedger::STORED]);
  } catch (const RecordError &e) {
    std::fprintf(stderr, "hearth-replay: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
