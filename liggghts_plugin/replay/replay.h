// hearth-replay's state and its step: the shells of every particle, which
// recorded history each follows (replay_assignment.h), one recorded thermal
// update at a time with the thermal step of fix heat/shells
// (hearth_thermal_step.h), and its outputs (dumps, ledger rows).
#ifndef HEARTH_REPLAY_REPLAY_H
#define HEARTH_REPLAY_REPLAY_H

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "hearth_bed_step.h"
#include "hearth_model_state.h"
#include "hearth_record.h"
#include "hearth_thermal_step.h"
#include "replay_assignment.h"
#include "replay_checkpoint.h"
#include "replay_contacts.h"
#include "replay_dump.h"
#include "replay_window.h"

namespace hearth_replay {

class Replay {
 public:
  Replay(const Window &w, const hearth::ThermalModel &model, const hearth::ShellState &s)
      : w_(w),
        m_(model),
        n_(model.nshells),
        nwall_(static_cast<int>(model.walls.size())),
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
    ledger_.assign(s.ledger.data(), nwall_, hearth::EnergyLedger::BATCH_SLOTS);
    step_ = s.step;
    if (step_ < w.first)
      throw RecordError("state step " + std::to_string(step_) + " is before the recordings (from " +
                        std::to_string(w.first) + ")");
    w.locate(step_, next_, segment_);
    last_positions_ = &w.frames.back();
    for (size_t k = next_; k-- > 0;)  // the latest positions up to the state
      if (!w.frames[k].x.empty()) {
        last_positions_ = &w.frames[k];
        break;
      }
    tag_in_slot_.resize(P.size());
    for (size_t i = 0; i < P.size(); i++) tag_in_slot_[i] = P[i].tag;
    flows_.assign(P.size() * hearth::flow_columns(nwall_), 0.0);
    members_.resize(P.size());
    for (size_t i = 0; i < P.size(); i++) members_[i] = static_cast<int>(i);
    particle_model_.reset(hearth::ModelState::create(m_, w.header, s));
    // The thermal parameters are fixed for the whole replay: each recorded
    // contact's conductance once.
    wall_h_.resize(w.frames.size());
    pair_h_.resize(w.frames.size());
    for (size_t f = 0; f < w.frames.size(); f++) {
      const hearth::ContactFrame &fr = w.frames[f];
      frame_conductances(
          m_, fr,
          [&](size_t k) -> const hearth::RecordedParticle & { return P[lookup(fr.walls[k].tag)]; },
          [&](size_t k, const hearth::RecordedParticle *&a, const hearth::RecordedParticle *&b) {
            a = &P[lookup(fr.pairs[k].tag_i)];
            b = &P[lookup(fr.pairs[k].tag_j)];
          },
          wall_h_[f], pair_h_[f]);
    }
  }

  long long step() const { return step_; }

  // Runs of up to K consecutive recorded updates played as one thermal
  // step over their summed dt: each contact's conductance (per slot and
  // wall, per pair of slots) and each slot's loss conductance averaged over
  // the run, a contact absent from an update counting 0 there.  The heat of
  // a run is then exact as long as the surface temperatures hold still over it
  // (their time scale is seconds, a run's K x 3 ms); the implicit step is
  // the fix's own.  Runs start at the prefix's and every window's first
  // update and never cross a window's end, so the assignments at window
  // starts are those of the update-by-update replay.  The radial model only:
  // the cells take each contact where it was.
  void merge_updates(int K) {
    if (K <= 1) return;
    if (particle_model_->directions())
      throw RecordError(
          "--merge-updates: the recording has cells (the contacts' directions "
          "change within a run); play it with --radial yes or --merge-updates 1");
    run_at_.assign(w_.frames.size(), -1);
    make_runs(0, w_.cycle_begin, K);
    for (size_t s = 0; s < w_.segments.size(); s++)
      make_runs(w_.segments[s].begin, w_.segments[s].end, K);
  }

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
  // re-assigns the particles with its first update, as at every window end.
  void begin() { permute_due_ = at_cycle_start() && strategy() != OWN; }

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
    const size_t K = w_.segments.size();
    stitch_cost_.resize(K);
    stitch_.resize(K);
    for (size_t s = 0; s < K; s++) {  // into window s from the end of the one before it
      const Segment &from = w_.segments[(s + K - 1) % K], &into = w_.segments[s];
      const hearth::ContactFrame &last = w_.frames[from.end - 1];
      const hearth::ContactFrame *first = NULL;
      for (size_t k = into.begin; k < into.end && !first; k++)
        if (!w_.frames[k].x.empty()) first = &w_.frames[k];
      if (first == &w_.frames[into.end - 1])
        throw RecordError("--stitch needs positions early in the window (record_positions): " +
                          into.path);
      stitch_cost_[s] = squared_distances(last, *first);
      stitch_[s] = hearth::min_cost_assignment(stitch_cost_[s], tag_in_slot_.size());
    }
    stitching_ = true;
  }

  // (distance / diameter)^2 from each slot's place in `a` to each slot's in `b`.
  std::vector<double> squared_distances(const hearth::ContactFrame &a,
                                        const hearth::ContactFrame &b) const {
    const size_t N = tag_in_slot_.size();
    std::vector<double> cost(N * N);
    for (size_t i = 0; i < N; i++)
      for (size_t j = 0; j < N; j++) {
        double d2 = 0.0;
        for (int c = 0; c < 3; c++) {
          const double d = a.x[3 * i + c] - b.x[3 * j + c];
          d2 += d * d;
        }
        const double d = 2.0 * w_.header.particles[j].radius;  // one diameter
        cost[i * N + j] = d2 / (d * d);
      }
    return cost;
  }

  // At the end of a cycle (the window begins again with the next update)?
  // Not at the window's own start: there the recorded histories continue.
  bool at_cycle_start() const {
    return segment_ >= 0 && next_ == w_.segments[segment_].begin && step_ > w_.start;
  }

  // Rank matching: slots ordered by their surface temperature at the
  // window's start, from `start` (a state of the same particles) or, if
  // NULL, from this replay's own state when it is there.
  void enable_matching(const hearth::ShellState *start) {
    const size_t N = tag_in_slot_.size();
    check_alike("--match");
    if (w_.segments.size() > 1)
      throw RecordError(
          "--match ranks by the temperatures at the window's start, which only "
          "the replay's own window has: it excludes --window");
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

  // One recorded thermal update, or a merged run of them (merge_updates)
  // when one starts here and ends at or before `horizon` (the next step an
  // output is due at); returns the step reached.
  long long advance(long long horizon = std::numeric_limits<long long>::max()) {
    // the draw for this cycle, due since the last one ended: outputs at a
    // window boundary (dumps) show each particle where its history ended
    if (permute_due_) {
      permute();
      permute_due_ = false;
    }
    const int r = run_at_.empty() ? -1 : run_at_[next_];
    if (r >= 0 && step_ + runs_[r].steps <= horizon) {
      const MergedRun &run = runs_[r];
      play_run(run, step_ + run.steps);
      if (run.positions) last_positions_ = run.positions;
      step_ += run.steps;
      next_ = run.end;
    } else {
      const hearth::ContactFrame &fr = w_.frames[next_];
      const long long prev = w_.prev_step[next_];
      play(fr, step_ + (fr.step - prev));
      if (!fr.x.empty()) last_positions_ = &fr;
      step_ += fr.step - prev;
      next_++;
    }
    if (segment_ < 0) {
      if (next_ < w_.cycle_begin) return step_;
      segment_ = 0;                                               // the prefix reached the window
      if (matching_ && slot_rank_order_.empty()) rank_slots(T_);  // --match self
    } else if (next_ == w_.segments[segment_].end) {
      segment_ = (segment_ + 1) % static_cast<int>(w_.segments.size());
      next_ = w_.segments[segment_].begin;
      permute_due_ = strategy() != OWN;
    }
    return step_;
  }

  // Everything that changes between updates, exactly (replay_checkpoint.h):
  // where the replay is in its recordings, who is in which slot, the shells
  // and the model's own values, the ledger, the assignments' random state.
  // What follows from the recordings and options is built again.
  void save(hearth::BinaryFile &f) const {
    f.put<int64_t>(step_);
    f.put<uint64_t>(next_);
    f.put<int32_t>(segment_);
    f.put<int32_t>(permute_due_);
    f.put<int64_t>(last_positions_ - w_.frames.data());
    put_sized(f, tag_in_slot_);
    put_sized(f, T_);
    put_sized(f, flows_);
    put_sized(f, ledger_.flat());
    std::ostringstream rng;
    rng << rng_;
    put_string(f, rng.str());
    put_sized(f, slot_start_z_);
    put_sized(f, slot_rank_order_);
    particle_model_->save(f);
  }

  void load(hearth::BinaryFile &f) {
    step_ = f.get<int64_t>();
    next_ = f.get<uint64_t>();
    segment_ = f.get<int32_t>();
    permute_due_ = f.get<int32_t>() != 0;
    const int64_t positions = f.get<int64_t>();
    if (next_ > w_.frames.size() || segment_ >= static_cast<int>(w_.segments.size()) ||
        positions < 0 || positions >= static_cast<int64_t>(w_.frames.size()))
      throw RecordError(f.path() + ": the checkpoint's place is not in these recordings");
    last_positions_ = &w_.frames[positions];
    const size_t N = w_.header.particles.size();
    get_sized(f, tag_in_slot_, "slots", N);
    get_sized(f, T_, "shells", T_.size());
    get_sized(f, flows_, "flows", flows_.size());
    std::vector<double> ledger;
    get_sized(f, ledger, "ledger entries", ledger_.flat().size());
    ledger_.assign(ledger.data(), nwall_);
    std::istringstream rng(get_string(f));
    rng >> rng_;
    if (rng.fail()) throw RecordError(f.path() + ": corrupt checkpoint (the random state)");
    get_sized(f, slot_start_z_, "match keys");
    get_sized(f, slot_rank_order_, "match order");
    particle_model_->load(f);
  }

  double mean_surface_temperature() const {
    double sum = 0.0;
    const size_t N = w_.header.particles.size();
    for (size_t i = 0; i < N; i++) sum += T_[i * n_ + n_ - 1];
    return sum / static_cast<double>(N);
  }

  // DIR/particles.<step>.txt (replay_dump.h): every slot, at the recorded
  // positions of the same phase.
  void write_dump(const std::string &dir, const std::string &fix_id) const {
    const std::vector<hearth::RecordedParticle> &P = w_.header.particles;
    const std::vector<double> &x = last_positions_->x;
    const int cols = hearth::flow_columns(nwall_);
    write_particle_dump(dir, step_, fix_id, n_, nwall_, *particle_model_, P.size(), [&](size_t i) {
      const DumpParticle d = {tag_in_slot_[i], P[i].type,         &x[3 * i], P[i].radius,
                              &T_[i * n_],     &flows_[i * cols], i};
      return d;
    });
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

  void rank_slots(const std::vector<double> &T) {
    const std::vector<double> key = rank_keys(T);
    slot_start_z_ = standardised(key);
    slot_rank_order_ = by_descending(key);
  }

  // The assignment strategy the enable_* calls chose.
  enum Strategy { OWN, MIXED, MATCHED, STITCHED, SPREAD, STITCHED_MATCHED };
  Strategy strategy() const {
    if (mixing_) return MIXED;
    if (stitching_ && matching_) return STITCHED_MATCHED;
    if (stitching_) return spread_ > 0.0 ? SPREAD : STITCHED;
    return matching_ ? MATCHED : OWN;
  }

  // At a window start: the particle now in slot i moves to slot perm[i]
  // (replay_assignment.h).
  void permute() {
    const size_t N = tag_in_slot_.size();
    Permutation perm;
    switch (strategy()) {
      case MIXED:
        perm = assign_mixed(N, rng_);
        break;
      case STITCHED_MATCHED:
        perm = assign_stitched_matched(stitch_cost_[segment_], standardised(rank_keys(T_)),
                                       slot_start_z_);
        break;
      case SPREAD:
        perm = assign_spread(stitch_cost_[segment_], N, spread_, rng_);
        break;
      case STITCHED:
        perm = assign_stitched(stitch_[segment_]);
        break;
      case MATCHED:
        perm = assign_matched(rank_keys(T_), slot_rank_order_);
        break;
      case OWN:
        return;
    }
    std::vector<double> T(T_.size());
    std::vector<int32_t> tags(N);
    for (size_t i = 0; i < N; i++) {
      std::copy(&T_[i * n_], &T_[i * n_] + n_, &T[perm[i] * n_]);
      tags[perm[i]] = tag_in_slot_[i];
    }
    T_.swap(T);
    tag_in_slot_.swap(tags);
    particle_model_->permute(perm);  // the model's own values go with the particle
  }

  // Each slot's loss conductance at this update: alpha*A over all, or with
  // loss_exposed_only over the slots the frame records as exposed.
  void loss_shares(const hearth::ContactFrame &fr) {
    const size_t N = w_.header.particles.size();
    long exposed = static_cast<long>(N);
    if (m_.loss_exposed_only) {
      if (fr.covered.size() != N) throw RecordError("the recording has no exposure flags");
      exposed = 0;
      for (size_t i = 0; i < N; i++) exposed += fr.covered[i] ? 0 : 1;
    }
    loss_share_.resize(N);
    for (size_t i = 0; i < N; i++)
      loss_share_[i] =
          m_.loss_conductance(static_cast<long>(N), exposed, m_.loss_exposed_only && fr.covered[i]);
  }

  // fn(k, i, j) for every recorded pair k of frame fr, i and j the slots of
  // its two particles.
  template <class Fn>
  void for_each_pair(const hearth::ContactFrame &fr, Fn fn) const {
    for (size_t k = 0; k < fr.pairs.size(); k++)
      fn(k, lookup(fr.pairs[k].tag_i), lookup(fr.pairs[k].tag_j));
  }

  // One recorded update, as fix heat/shells makes it: every slot turned by
  // its recorded rotation first (the model that has them); then the
  // recorded contacts into the bed step (hearth::bed_step, the fix's own).
  // step_new: the step it reaches.
  void play(const hearth::ContactFrame &fr, long long step_new) {
    const bool directions = particle_model_->directions();
    particle_model_->turn(fr);
    contacts_.clear();
    if (m_.particle_particle) {
      const std::vector<hearth::ContactConductance> &H = pair_h_[next_];
      for_each_pair(fr, [&](size_t k, int i, int j) {
        hearth::BedPair p = {i, j, true, H[k], {0.0, 0.0, 0.0}};
        for (int d = 0; directions && d < 3; d++) p.u[d] = fr.pair_u[3 * k + d];
        contacts_.pairs.push_back(p);
      });
    }
    loss_shares(fr);
    const std::vector<hearth::ContactConductance> &H = wall_h_[next_];
    for (size_t e = 0; e < fr.walls.size(); e++) {
      const int group = fr.wall_group.empty() ? 0 : fr.wall_group[e];
      hearth::BedWallContact c = {
          lookup(fr.walls[e].tag), fr.walls[e].wall, H[e], {0.0, 0.0, 0.0}, group};
      for (int d = 0; directions && d < 3; d++) c.u[d] = fr.wall_u[3 * e + d];
      contacts_.walls.push_back(c);
    }
    if (!update_bed(step_new, fr.dt, contacts_, loss_share_))
      throw RecordError("wall contacts of a particle not in the recording (frame at step " +
                        std::to_string(fr.step) + ")");
  }

  // A merged run of recorded updates [begin, end): its contacts with their
  // conductances averaged over the run, the slots' loss conductances, and
  // the last frame in it with positions (or NULL).
  struct MergedRun {
    size_t begin, end;
    long long steps;
    double dt;
    hearth::BedContacts contacts;
    std::vector<double> loss;
    const hearth::ContactFrame *positions;
  };

  // The runs of frames [begin, end), K at a time (the last may be shorter).
  void make_runs(size_t begin, size_t end, int K) {
    const size_t N = w_.header.particles.size();
    for (size_t b = begin; b < end; b += K) {
      MergedRun run;
      run.begin = b;
      run.end = std::min(end, b + K);
      run.steps = 0;
      run.dt = 0.0;
      run.positions = NULL;
      run.loss.assign(N, 0.0);
      std::vector<TimedContact> walls, pairs;
      for (size_t f = run.begin; f < run.end; f++) {
        const hearth::ContactFrame &fr = w_.frames[f];
        run.steps += fr.step - w_.prev_step[f];
        run.dt += fr.dt;
        if (!fr.x.empty()) run.positions = &fr;
        loss_shares(fr);
        for (size_t i = 0; i < N; i++) run.loss[i] += loss_share_[i] * fr.dt;
        for (size_t e = 0; e < fr.walls.size(); e++) {
          const hearth::ContactConductance &h = wall_h_[f][e];
          const long long slot = lookup(fr.walls[e].tag);
          const TimedContact c = {((slot * nwall_ + fr.walls[e].wall) << 1) | (h.near() ? 1 : 0), h,
                                  fr.dt};
          walls.push_back(c);
        }
        if (!m_.particle_particle) continue;
        for_each_pair(fr, [&](size_t k, int i, int j) {
          const hearth::ContactConductance &h = pair_h_[f][k];
          const long long lo = std::min(i, j), hi = std::max(i, j);
          const TimedContact c = {((lo * static_cast<long long>(N) + hi) << 1) | (h.near() ? 1 : 0),
                                  h, fr.dt};
          pairs.push_back(c);
        });
      }
      for (size_t i = 0; i < N; i++) run.loss[i] /= run.dt;
      merge_keyed(walls, run.dt);
      merge_keyed(pairs, run.dt);
      // the wall contacts grouped by slot in ascending order (members_), as bed_step takes them
      for (size_t k = 0; k < walls.size(); k++) {
        const long long slot_wall = walls[k].key >> 1;
        hearth::BedWallContact c = {static_cast<int>(slot_wall / nwall_),
                                    static_cast<int>(slot_wall % nwall_),
                                    walls[k].h,
                                    {0.0, 0.0, 0.0},
                                    0};  // the radial model: the group's radius is in h
        run.contacts.walls.push_back(c);
      }
      for (size_t k = 0; k < pairs.size(); k++) {
        const long long ij = pairs[k].key >> 1;
        hearth::BedPair p = {static_cast<int>(ij / static_cast<long long>(N)),
                             static_cast<int>(ij % static_cast<long long>(N)),
                             true,
                             pairs[k].h,
                             {0.0, 0.0, 0.0}};
        run.contacts.pairs.push_back(p);
      }
      run_at_[b] = static_cast<int>(runs_.size());
      runs_.push_back(std::move(run));
    }
  }

  // A contact's conductance over one update of dt [s], keyed by its slot and
  // wall or its pair of slots (and whether it is a near contact).
  struct TimedContact {
    long long key;
    hearth::ContactConductance h;
    double dt;
    bool operator<(const TimedContact &o) const { return key < o.key; }
  };

  // Sorts by key and merges equal keys: the conductances become their means
  // over the run of length dt [s]; the contact radius and the near gaps
  // their means over the updates the contact was there.
  static void merge_keyed(std::vector<TimedContact> &v, double dt) {
    std::stable_sort(v.begin(), v.end());
    size_t out = 0;
    for (size_t k = 0; k < v.size();) {
      hearth::ContactConductance h = {0.0, 0.0, 0.0, 0.0, 0.0};
      double present = 0.0;
      size_t l = k;
      for (; l < v.size() && v[l].key == v[k].key; l++) {
        const hearth::ContactConductance &c = v[l].h;
        const double t = v[l].dt;
        h.solid += c.solid * t;
        h.gas += c.gas * t;
        h.a_c += c.a_c * t;
        h.gap_inner += c.gap_inner * t;
        h.gap_outer += c.gap_outer * t;
        present += t;
      }
      h.solid /= dt;
      h.gas /= dt;
      h.a_c /= present;
      h.gap_inner /= present;
      h.gap_outer /= present;
      v[out].key = v[k].key;
      v[out].h = h;
      out++;
      k = l;
    }
    v.resize(out);
  }

  // One bed step over dt [s] reaching step_new (hearth::bed_step, the fix's
  // own) with these contacts and each slot's loss conductance; false if a
  // wall contact fell out of the slots' order.
  bool update_bed(long long step_new, double dt, const hearth::BedContacts &contacts,
                  const std::vector<double> &loss) {
    const std::vector<hearth::RecordedParticle> &P = w_.header.particles;
    const size_t N = P.size();
    hearth::ParticleStep &step_model = particle_model_->step();
    step_model.begin(N, step_new, w_.header.timestep);
    const int cols = hearth::flow_columns(nwall_);
    bed_.resize(N);
    for (size_t i = 0; i < N; i++) {
      hearth::BedParticle b = {P[i].type, P[i].radius, P[i].mass,        &T_[i * n_],
                               NULL,      NULL,        &flows_[i * cols]};
      particle_model_->views(i, b);
      bed_[i] = b;
    }
    for (int k = 0; k < hearth::CONTACT_STATS; k++) stats_[k] = 0.0;
    return hearth::bed_step(m_, step_model, dt, bed_, members_, contacts, loss, ledger_, stats_,
                            g_) == contacts.walls.size();
  }

  // A merged run (merge_updates) as one update over its dt.
  void play_run(const MergedRun &run, long long step_new) {
    if (!update_bed(step_new, run.dt, run.contacts, run.loss))
      throw RecordError("merged wall contacts out of slot order (a bug)");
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
  std::vector<double> T_, flows_, g_;
  // the bed step: the particle model (its step and its values beside the
  // shells), this update's particles and contacts
  std::unique_ptr<hearth::ModelState> particle_model_;
  std::vector<hearth::BedParticle> bed_;
  std::vector<int> members_;  // every slot
  hearth::BedContacts contacts_;
  double stats_[hearth::CONTACT_STATS];  // contact statistics of the update (not output)
  std::vector<std::vector<hearth::ContactConductance>> wall_h_;  // per frame, per entry
  std::vector<std::vector<hearth::ContactConductance>> pair_h_;
  long long step_;
  size_t next_;
  int segment_;  // the window being played (-1: the prefix)
  const hearth::ContactFrame *last_positions_;
  std::vector<int32_t> tag_in_slot_;  // which particle replays slot i's history
  bool permute_due_ = false;          // a window ended: re-assign before the next update
  bool mixing_ = false, matching_ = false, stitching_ = false;
  double spread_ = 0.0;  // stochastic stitching's kernel width [diameters]
  // per window s, into it from the end of the window before:
  std::vector<Permutation> stitch_;               // the least-squares assignment
  std::vector<std::vector<double>> stitch_cost_;  // (distance / diameter)^2, slot end -> slot start
  std::vector<double> slot_start_z_;              // standardised match keys at the window's start
  MatchKey match_key_ = SURFACE;
  Permutation slot_rank_order_;  // slots by recorded start temperature, hottest first
  std::mt19937_64 rng_;
  std::vector<double> loss_share_;  // per slot, this update [W/K]
  std::vector<MergedRun> runs_;     // merge_updates: the runs of updates played as one
  std::vector<int> run_at_;         // per frame: the run starting there, or -1
};

// A row of the deck's ledger (fix ave/time: step, t_min, mean T, then the
// ledger part of fix heat/shells' vector, hearth_outputs.def).
inline void write_ledger_row(FILE *fp, long long step, double timestep, double T_mean,
                             const hearth::EnergyLedger &L) {
  std::fprintf(fp, "%lld %.10g %.15g", step, step * timestep / 60.0, T_mean);
  const std::vector<double> v = hearth::ledger_values(L);
  for (size_t k = 0; k < v.size(); k++) std::fprintf(fp, " %.15g", v[k]);
  std::fprintf(fp, "\n");
}

}  // namespace hearth_replay

#endif
