// fix heat/shells keyword `record`: the contacts and states of a window of
// thermal updates, gathered on rank 0 and written in the formats of
// hearth_record.h for hearth-replay.
#include <algorithm>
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

// Shells of the whole group in tag order and the global ledger, on rank 0.
hearth::ShellState FixHeatShells::gather_state() {
  const int n = model_.nshells;
  std::vector<double> local;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    local.push_back(atom->tag[i]);
    local.insert(local.end(), shells_[i], shells_[i] + n);
  }
  hearth::ShellState st;
  st.step = update->ntimestep;
  st.nshells = n;
  st.nwall = static_cast<int>(walls_.size());
  st.ledger = ledger_totals();
  st.ledger.resize(hearth::EnergyLedger::size(st.nwall));
  std::vector<double> all = gather_to_root(world, comm->me, comm->nprocs, local);
  if (comm->me != 0) return st;
  const size_t count = all.size() / (n + 1);
  std::vector<std::pair<int32_t, size_t> > order;
  for (size_t k = 0; k < count; k++)
    order.push_back(std::make_pair(static_cast<int32_t>(all[k * (n + 1)]), k));
  std::sort(order.begin(), order.end());
  for (size_t k = 0; k < count; k++) {
    st.tags.push_back(order[k].first);
    const double *T = &all[order[k].second * (n + 1) + 1];
    st.T.insert(st.T.end(), T, T + n);
  }
  return st;
}

// Contacts of this update (and positions if asked) from all processes.
void FixHeatShells::gather_frame(hearth::ContactFrame &frame, bool positions) {
  frame.walls = gather_to_root(world, comm->me, comm->nprocs, rec_walls_);
  frame.pairs = gather_to_root(world, comm->me, comm->nprocs, rec_pairs_);
  std::sort(frame.walls.begin(), frame.walls.end(), by_tag_wall);
  std::sort(frame.pairs.begin(), frame.pairs.end(), by_tags);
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
      hearth::write_frame(*record_file_, frame);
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

