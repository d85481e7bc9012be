// fix heat/shells keyword `record`: the contacts and states of a window of
// thermal updates, gathered on rank 0 and written in the formats of
// hearth_record.h for hearth-replay.
#include <algorithm>
#include <cstdlib>
#include <cstdio>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_heat_shells.h"
#include "update.h"

using namespace LAMMPS_NS;

/* ------------------------------------------- steady-state replay recording */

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

void FixHeatShells::record_error(const std::string &what) const {
  error->one(FLERR, ("fix heat/shells record: " + what).c_str());
}

// Shells of the whole group in tag order and the global ledger, on rank 0;
// with cells also every node and the orientation.
hearth::ShellState FixHeatShells::gather_state() {
  const int n = model_.nshells;
  const int nodes = cell_nodes();
  const int width = 1 + n + (ncells_ > 0 ? nodes + 4 : 0);   // tag, shells, nodes, q
  std::vector<double> local;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    local.push_back(atom->tag[i]);
    local.insert(local.end(), shells_[i], shells_[i] + n);
    if (ncells_ == 0) continue;
    local.insert(local.end(), cellT_[i], cellT_[i] + nodes);
    local.insert(local.end(), orient_[i], orient_[i] + 4);
  }
  hearth::ShellState st;
  st.step = update->ntimestep;
  st.nshells = n;
  st.nwall = static_cast<int>(walls_.size());
  st.nodes = nodes;
  st.last_conduct_step = ncells_ > 0 ? last_conduct_step_ : 0;
  st.ledger = ledger_totals();
  st.ledger.resize(hearth::EnergyLedger::batch_size(st.nwall));
  std::vector<double> all = gather_to_root(world, comm->me, comm->nprocs, local);
  if (comm->me != 0) return st;
  const size_t count = all.size() / width;
  std::vector<std::pair<int32_t, size_t> > order;
  for (size_t k = 0; k < count; k++)
    order.push_back(std::make_pair(static_cast<int32_t>(all[k * width]), k));
  std::sort(order.begin(), order.end());
  for (size_t k = 0; k < count; k++) {
    st.tags.push_back(order[k].first);
    const double *row = &all[order[k].second * width + 1];
    st.T.insert(st.T.end(), row, row + n);
    if (ncells_ == 0) continue;
    st.cellT.insert(st.cellT.end(), row + n, row + n + nodes);
    st.q.insert(st.q.end(), row + n + nodes, row + n + nodes + 4);
  }
  return st;
}

namespace {
// The entries sorted by `less` and their 3-float directions (empty: none) in the same order.
template <class T, class Less>
void sort_with_directions(std::vector<T> &entries, std::vector<float> &u, Less less) {
  std::vector<size_t> order(entries.size());
  for (size_t k = 0; k < order.size(); k++) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return less(entries[a], entries[b]); });
  std::vector<T> sorted(entries.size());
  std::vector<float> su(u.size());
  for (size_t k = 0; k < order.size(); k++) {
    sorted[k] = entries[order[k]];
    if (!u.empty())
      for (int d = 0; d < 3; d++) su[3 * k + d] = u[3 * order[k] + d];
  }
  entries.swap(sorted);
  u.swap(su);
}
}  // namespace

// Contacts of this update (and positions if asked) from all processes; with
// cells their directions and every atom's rotation.
void FixHeatShells::gather_frame(hearth::ContactFrame &frame, bool positions) {
  frame.walls = gather_to_root(world, comm->me, comm->nprocs, rec_walls_);
  frame.pairs = gather_to_root(world, comm->me, comm->nprocs, rec_pairs_);
  if (ncells_ > 0) {
    frame.wall_u = gather_to_root(world, comm->me, comm->nprocs, rec_wall_u_);
    frame.pair_u = gather_to_root(world, comm->me, comm->nprocs, rec_pair_u_);
    std::vector<double> turns = gather_to_root(world, comm->me, comm->nprocs, rec_turn_);
    std::vector<std::pair<int32_t, size_t> > order;
    for (size_t k = 0; k < turns.size() / 4; k++)
      order.push_back(std::make_pair(static_cast<int32_t>(turns[4 * k]), k));
    std::sort(order.begin(), order.end());
    frame.turn.clear();
    for (size_t k = 0; k < order.size(); k++)
      for (int d = 1; d < 4; d++) frame.turn.push_back(static_cast<float>(turns[4 * order[k].second + d]));
  }
  frame.covered.clear();
  if (model_.loss_exposed_only) {   // who was covered, in tag order
    std::vector<int32_t> local;
    for (int i = 0; i < atom->nlocal; i++)
      if (atom->mask[i] & groupbit) local.push_back(covered_[i] ? -atom->tag[i] : atom->tag[i]);
    std::vector<int32_t> all = gather_to_root(world, comm->me, comm->nprocs, local);
    std::sort(all.begin(), all.end(),
              [](int32_t a, int32_t b) { return std::abs(a) < std::abs(b); });
    for (size_t k = 0; k < all.size(); k++) frame.covered.push_back(all[k] < 0 ? 1 : 0);
  }
  sort_with_directions(frame.walls, frame.wall_u, by_tag_wall);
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

// Called after every thermal update and at a run's setup: opens the window
// at record_start_ (header + start state), writes one frame per update inside
// it, closes it at record_end_ (end state; files renamed from .part).
void FixHeatShells::record_update() {
  if (record_start_ < 0) return;
  const bigint now = update->ntimestep;
  const std::string contacts = record_prefix_ + ".contacts";
  if (now == record_start_ && !recording_now_) {
    std::vector<hearth::RecordedParticle> local;
    for (int i = 0; i < atom->nlocal; i++) {
      if (!(atom->mask[i] & groupbit)) continue;
      hearth::RecordedParticle p = {atom->tag[i], atom->type[i], atom->radius[i], atom->rmass[i]};
      local.push_back(p);
    }
    hearth::ContactsHeader header;
    header.model = model_;
    header.timestep = update->dt;
    header.window_start_step = record_start_;
    header.ncells = ncells_;
    header.ncell_shells = ncells_ > 0 ? ncell_shells_ : 0;
    header.conduct_interval = ncells_ > 0 ? static_cast<int64_t>(cell_every_now_) * nevery : 0;
    header.particles = gather_to_root(world, comm->me, comm->nprocs, local);
    std::sort(header.particles.begin(), header.particles.end(), by_tag_particle);
    hearth::ShellState start = gather_state();
    if (comm->me == 0) {
      try {
        record_file_.reset(new hearth::BinaryFile(contacts + ".part", "wb"));
        hearth::write_contacts_header(*record_file_, header);
        hearth::write_state(record_prefix_ + ".start.state", start);
      } catch (const hearth::RecordError &e) {
        record_error(e.what());
      }
    }
    recording_now_ = true;
    return;
  }
  if (!recording_now_ || now <= record_start_ || now > record_end_) return;
  hearth::ContactFrame frame;
  frame.step = now;
  frame.dt = static_cast<double>(now - last_update_step_) * update->dt;
  const bool positions =
      now == record_end_ || (record_positions_ > 0 && now % record_positions_ == 0);
  gather_frame(frame, positions);
  const bool closing = now == record_end_;
  hearth::ShellState end;
  if (closing) end = gather_state();
  if (comm->me == 0) {
    try {
      hearth::write_frame(*record_file_, frame, ncells_ > 0,
                          model_.loss_exposed_only);
      if (closing) {
        record_file_->close();
        record_file_.reset();
        if (std::rename((contacts + ".part").c_str(), contacts.c_str()) != 0)
          throw hearth::RecordError(contacts + ": cannot rename from .part");
        hearth::write_state(record_prefix_ + ".end.state", end);
      }
    } catch (const hearth::RecordError &e) {
      record_error(e.what());
    }
  }
  if (closing) recording_now_ = false;
}

