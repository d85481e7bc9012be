// fix heat/shells keyword `record`: the contacts and states of a window of
// thermal updates, gathered on rank 0 and written in the formats of
// hearth_record.h for hearth-replay.
#include "heat_recorder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_heat_shells.h"
#include "heat_particle_model.h"
#include "update.h"

using namespace LAMMPS_NS;

namespace {

// Concatenation of every process's `local` on rank 0 (empty elsewhere).
template <class T>
std::vector<T> gather_to_root(MPI_Comm world, int me, int nprocs, const std::vector<T> &local) {
  const int bytes = static_cast<int>(local.size() * sizeof(T));
  std::vector<int> counts(nprocs, 0), displs(nprocs, 0);
  MPI_Gather(const_cast<int *>(&bytes), 1, MPI_INT, counts.data(), 1, MPI_INT, 0, world);
  std::vector<T> all;
  if (me == 0) {
    int total = 0;
    for (int p = 0; p < nprocs; p++) {
      displs[p] = total;
      total += counts[p];
    }
    all.resize(total / sizeof(T));
  }
  MPI_Gatherv(local.empty() ? NULL : const_cast<T *>(local.data()), bytes, MPI_BYTE,
              all.empty() ? NULL : all.data(), counts.data(), displs.data(), MPI_BYTE, 0, world);
  return all;
}

struct TaggedPosition {
  int32_t tag;
  double x[3];
};

bool by_tag_wall(const hearth::WallContactEntry &a, const hearth::WallContactEntry &b) {
  return a.tag != b.tag ? a.tag < b.tag : a.wall < b.wall;
}
bool by_tags(const hearth::PairContactEntry &a, const hearth::PairContactEntry &b) {
  return a.tag_i != b.tag_i ? a.tag_i < b.tag_i : a.tag_j < b.tag_j;
}
bool by_tag_position(const TaggedPosition &a, const TaggedPosition &b) { return a.tag < b.tag; }
bool by_tag_particle(const hearth::RecordedParticle &a, const hearth::RecordedParticle &b) {
  return a.tag < b.tag;
}

}  // namespace

namespace {
// The entries sorted by `less`, their 3-float directions and their facet
// groups (each empty: none) in the same order.
template <class T, class Less>
void sort_with_directions(std::vector<T> &entries, std::vector<float> &u, Less less,
                          std::vector<uint8_t> *groups = NULL) {
  std::vector<size_t> order(entries.size());
  for (size_t k = 0; k < order.size(); k++) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return less(entries[a], entries[b]); });
  std::vector<T> sorted(entries.size());
  std::vector<float> su(u.size());
  std::vector<uint8_t> sg(groups ? groups->size() : 0);
  for (size_t k = 0; k < order.size(); k++) {
    sorted[k] = entries[order[k]];
    if (!u.empty())
      for (int d = 0; d < 3; d++) su[3 * k + d] = u[3 * order[k] + d];
    if (!sg.empty()) sg[k] = (*groups)[order[k]];
  }
  entries.swap(sorted);
  u.swap(su);
  if (groups) groups->swap(sg);
}
}  // namespace

// A particle of the group as an open recording lists it (gathered as bytes).
struct HeatRecorder::Member {
  int32_t tag, type, logged, pad;
  int64_t seen;
  double radius, mass, x[3];
};

HeatRecorder::HeatRecorder(FixHeatShells *fix, const RecordOptions &o)
    : Pointers(fix->lammps()),
      fix_(fix),
      o_(o),
      directions_(fix->particles().records_directions()),
      open_(false),
      recording_now_(false) {}

std::vector<HeatRecorder::Member> HeatRecorder::gather_members() {
  const HeatFeed &feed = fix_->feed();
  std::vector<Member> local;
  for (int i = 0; i < atom->nlocal; i++) {
    // an atom not seen by an update yet joins at the next (it is charged there)
    if (!(atom->mask[i] & fix_->groupbit) || feed.seen(i) < 0) continue;
    Member m = {atom->tag[i],           atom->type[i],
                feed.logged(i) ? 1 : 0, 0,
                feed.seen(i),           atom->radius[i],
                atom->rmass[i],         {atom->x[i][0], atom->x[i][1], atom->x[i][2]}};
    local.push_back(m);
  }
  std::vector<Member> all = gather_to_root(world, comm->me, comm->nprocs, local);
  std::sort(all.begin(), all.end(), [](const Member &a, const Member &b) { return a.tag < b.tag; });
  return all;
}

// Rank 0: who is new since the last update (a tag with another step seen is
// a new particle: LIGGGHTS may give a gone atom's tag to a new one), who
// is gone, who entered the discharge log at this update.
void HeatRecorder::membership(const std::vector<Member> &now, hearth::ContactFrame &frame) {
  if (comm->me != 0) return;
  size_t k = 0;
  for (size_t j = 0; j < now.size(); j++) {
    while (k < member_tags_.size() && member_tags_[k] < now[j].tag)
      frame.left.push_back(member_tags_[k++]);
    const bool known =
        k < member_tags_.size() && member_tags_[k] == now[j].tag && member_seen_[k] == now[j].seen;
    if (k < member_tags_.size() && member_tags_[k] == now[j].tag && !known)
      frame.left.push_back(member_tags_[k]);  // the tag's old particle went
    if (!known) {
      const hearth::RecordedParticle p = {now[j].tag, now[j].type, now[j].radius, now[j].mass};
      frame.joined.push_back(p);
    }
    if (now[j].logged && !(known && member_logged_[k])) frame.logged.push_back(now[j].tag);
    if (k < member_tags_.size() && member_tags_[k] == now[j].tag) k++;
  }
  while (k < member_tags_.size()) frame.left.push_back(member_tags_[k++]);
  member_tags_.clear();
  member_seen_.clear();
  member_logged_.clear();
  for (size_t j = 0; j < now.size(); j++) {
    member_tags_.push_back(now[j].tag);
    member_seen_.push_back(now[j].seen);
    member_logged_.push_back(now[j].logged);
  }
}

void HeatRecorder::record_error(const std::string &what) const {
  error->one(FLERR, ("fix heat/shells record: " + what).c_str());
}

// The unit vector sign * v / |v| as three floats (the replay's contact directions).
void HeatRecorder::push_direction(std::vector<float> &out, const double *v, double sign) {
  const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  for (int d = 0; d < 3; d++) out.push_back(static_cast<float>(sign * v[d] / norm));
}

void HeatRecorder::setup() {
  if (o_.start < 0 || recording_now_) return;
  const bigint now = update->ntimestep;
  if (now > o_.start && now < o_.end) {
    char msg[512];
    std::snprintf(msg, sizeof(msg),
                  "keyword 'record': this run starts at step %ld, inside the window "
                  "(%ld, %ld]; the window must start in this run (e.g. resume from "
                  "the restart at step %ld or earlier)",
                  static_cast<long>(now), static_cast<long>(o_.start), static_cast<long>(o_.end),
                  static_cast<long>(o_.start));
    error->fix_error(FLERR, fix_, msg);
  }
  if (now == o_.start) record(-1);  // the window opens at this run's start
}

// this update belongs to the recorded window (start, end]
void HeatRecorder::begin_update(bigint now) {
  recording_now_ = recording_now_ && now > o_.start && now <= o_.end;
  walls_.clear();
  wall_groups_.clear();
  pairs_.clear();
  wall_u_.clear();
  pair_u_.clear();
  turns_.clear();
}

void HeatRecorder::wall_contact(int tag, int wall, double F_n, const double *to_contact,
                                int group) {
  if (!recording_now_) return;
  hearth::WallContactEntry e = {tag, static_cast<int32_t>(wall), F_n};
  walls_.push_back(e);
  if (directions_) push_direction(wall_u_, to_contact, 1.0);
  if (layout_.groups) wall_groups_.push_back(static_cast<uint8_t>(group));
}

// each pair once, whatever the processes: the caller skips a ghost pair's
// second sighting; the direction from the lower tag to the higher
void HeatRecorder::pair_contact(int tag_i, int tag_j, double F_n, const double *ij) {
  if (!recording_now_) return;
  hearth::PairContactEntry e = {std::min(tag_i, tag_j), std::max(tag_i, tag_j), F_n};
  pairs_.push_back(e);
  if (directions_) push_direction(pair_u_, ij, tag_i < tag_j ? 1.0 : -1.0);
}

void HeatRecorder::after_update(bigint last) { record(last); }

// Shells of the whole group in tag order and the global ledger, on rank 0;
// the model adds its own per-atom values (with cells every node and the
// orientation).
hearth::ShellState HeatRecorder::gather_state() {
  const HeatParticleModel &model = fix_->particles();
  const int n = fix_->thermal_model().nshells;
  // tag, shells, the model's values; open: the step seen and the logged flag
  const int width = 1 + n + model.state_values() + (open_ ? 2 : 0);
  const int groupbit = fix_->groupbit;
  std::vector<double> local;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit) || (open_ && fix_->feed().seen(i) < 0)) continue;
    local.push_back(atom->tag[i]);
    local.insert(local.end(), fix_->shells()[i], fix_->shells()[i] + n);
    model.state_row(i, local);
    if (!open_) continue;
    local.push_back(static_cast<double>(fix_->feed().seen(i)));
    local.push_back(fix_->feed().logged(i) ? 1.0 : 0.0);
  }
  hearth::ShellState st;
  st.step = update->ntimestep;
  st.nshells = n;
  st.nwall = fix_->nwalls();
  model.state_info(st);
  st.ledger = fix_->ledger_totals();
  st.open = open_;  // a fed floor's state: the whole ledger, who joined when
  st.ledger.resize(open_ ? hearth::EnergyLedger::size(st.nwall)
                         : hearth::EnergyLedger::batch_size(st.nwall));
  std::vector<double> all = gather_to_root(world, comm->me, comm->nprocs, local);
  if (comm->me != 0) return st;
  const size_t count = all.size() / width;
  std::vector<std::pair<int32_t, size_t>> order;
  for (size_t k = 0; k < count; k++)
    order.push_back(std::make_pair(static_cast<int32_t>(all[k * width]), k));
  std::sort(order.begin(), order.end());
  for (size_t k = 0; k < count; k++) {
    st.tags.push_back(order[k].first);
    const double *row = &all[order[k].second * width + 1];
    st.T.insert(st.T.end(), row, row + n);
    model.state_from_row(row + n, st);
    if (!open_) continue;
    st.seen.push_back(static_cast<int64_t>(row[n + model.state_values()]));
    st.logged.push_back(row[n + model.state_values() + 1] != 0.0 ? 1 : 0);
  }
  return st;
}

// Contacts of this update (and positions if asked) from all processes; with
// directions also every atom's rotation.
void HeatRecorder::gather_frame(hearth::ContactFrame &frame, bool positions) {
  const int groupbit = fix_->groupbit;
  frame.walls = gather_to_root(world, comm->me, comm->nprocs, walls_);
  frame.wall_group = gather_to_root(world, comm->me, comm->nprocs, wall_groups_);
  frame.pairs = gather_to_root(world, comm->me, comm->nprocs, pairs_);
  if (directions_) {
    frame.wall_u = gather_to_root(world, comm->me, comm->nprocs, wall_u_);
    frame.pair_u = gather_to_root(world, comm->me, comm->nprocs, pair_u_);
    std::vector<double> turns = gather_to_root(world, comm->me, comm->nprocs, turns_);
    std::vector<std::pair<int32_t, size_t>> order;
    for (size_t k = 0; k < turns.size() / 4; k++)
      order.push_back(std::make_pair(static_cast<int32_t>(turns[4 * k]), k));
    std::sort(order.begin(), order.end());
    frame.turn.clear();
    for (size_t k = 0; k < order.size(); k++)
      for (int d = 1; d < 4; d++)
        frame.turn.push_back(static_cast<float>(turns[4 * order[k].second + d]));
  }
  frame.covered.clear();
  if (fix_->thermal_model().loss_exposed_only) {  // who was covered, in tag order
    const std::vector<char> &covered = fix_->covered();
    std::vector<int32_t> local;
    for (int i = 0; i < atom->nlocal; i++)
      if (atom->mask[i] & groupbit) local.push_back(covered[i] ? -atom->tag[i] : atom->tag[i]);
    std::vector<int32_t> all = gather_to_root(world, comm->me, comm->nprocs, local);
    std::sort(all.begin(), all.end(),
              [](int32_t a, int32_t b) { return std::abs(a) < std::abs(b); });
    for (size_t k = 0; k < all.size(); k++) frame.covered.push_back(all[k] < 0 ? 1 : 0);
  }
  sort_with_directions(frame.walls, frame.wall_u, by_tag_wall,
                       layout_.groups ? &frame.wall_group : NULL);
  sort_with_directions(frame.pairs, frame.pair_u, by_tags);
  frame.x.clear();
  if (!positions) return;
  std::vector<TaggedPosition> local;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    TaggedPosition p = {atom->tag[i], {atom->x[i][0], atom->x[i][1], atom->x[i][2]}};
    local.push_back(p);
  }
  std::vector<TaggedPosition> all = gather_to_root(world, comm->me, comm->nprocs, local);
  std::sort(all.begin(), all.end(), by_tag_position);
  for (size_t k = 0; k < all.size(); k++) frame.x.insert(frame.x.end(), all[k].x, all[k].x + 3);
}

// After every thermal update and at a run's setup: opens the window at its
// start (header + start state), writes one frame per update inside it,
// closes it at its end (end state; files renamed from .part).  last: the
// step of the update before (a frame's dt).
void HeatRecorder::record(bigint last) {
  if (o_.start < 0) return;
  const bigint now = update->ntimestep;
  const std::string contacts = o_.prefix + ".contacts";
  const int groupbit = fix_->groupbit;
  if (now == o_.start && !recording_now_) {
    open_ = fix_->feed().fed();
    std::vector<hearth::RecordedParticle> local;
    for (int i = 0; i < atom->nlocal; i++) {
      if (!(atom->mask[i] & groupbit) || (open_ && fix_->feed().seen(i) < 0)) continue;
      hearth::RecordedParticle p = {atom->tag[i], atom->type[i], atom->radius[i], atom->rmass[i]};
      local.push_back(p);
    }
    recorded_count_ = fix_->group_count();
    hearth::ContactsHeader header;
    if (open_) {  // a fed floor: its feed, the ledger's reference, where each particle starts
      header.open = true;
      header.T_feed = fix_->feed().feed_temperature();
      header.T_ref = fix_->feed().reference_temperature();
      hearth::ContactFrame none;
      member_tags_.clear();
      member_seen_.clear();
      member_logged_.clear();
      const std::vector<Member> members = gather_members();
      membership(members, none);
      for (size_t k = 0; k < members.size(); k++)
        header.x0.insert(header.x0.end(), members[k].x, members[k].x + 3);
    }
    header.model = fix_->thermal_model();
    header.timestep = update->dt;
    header.window_start_step = o_.start;
    fix_->particles().describe(header);
    header.particles = gather_to_root(world, comm->me, comm->nprocs, local);
    std::sort(header.particles.begin(), header.particles.end(), by_tag_particle);
    layout_ = hearth::FrameLayout(header);
    hearth::ShellState start = gather_state();
    if (comm->me == 0) {
      try {
        file_.reset(new hearth::BinaryFile(contacts + ".part", "wb"));
        hearth::write_contacts_header(*file_, header);
        hearth::write_state(o_.prefix + ".start.state", start);
      } catch (const hearth::RecordError &e) {
        record_error(e.what());
      }
    }
    recording_now_ = true;
    return;
  }
  if (!recording_now_ || now <= o_.start || now > o_.end) return;
  hearth::ContactFrame frame;
  frame.step = now;
  frame.dt = static_cast<double>(now - last) * update->dt;
  const bool positions = now == o_.end || (o_.positions > 0 && now % o_.positions == 0);
  gather_frame(frame, positions);
  if (open_) {
    membership(gather_members(), frame);
  } else if (fix_->group_count() != recorded_count_) {
    char msg[320];
    std::snprintf(msg, sizeof(msg),
                  "%ld particle(s) in the group at step %ld, %ld at the window's start: "
                  "particles joined or left a batch's recording; on a fed floor give a feed "
                  "keyword (feed_temperature, feed_stream or discharge_log)",
                  static_cast<long>(fix_->group_count()), static_cast<long>(now),
                  static_cast<long>(recorded_count_));
    record_error(msg);
  }
  const bool closing = now == o_.end;
  hearth::ShellState end;
  if (closing) end = gather_state();
  if (comm->me == 0) {
    try {
      hearth::write_frame(*file_, frame, layout_);
      if (closing) {
        file_->close();
        file_.reset();
        hearth::publish_part(contacts);
        hearth::write_state(o_.prefix + ".end.state", end);
      }
    } catch (const hearth::RecordError &e) {
      record_error(e.what());
    }
  }
  if (closing) recording_now_ = false;
}
