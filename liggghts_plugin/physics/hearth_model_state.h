// A particle model as a LIGGGHTS-free caller (hearth-replay) holds it: its
// part of the bed step (hearth::ParticleStep, hearth_bed_step.h) and what it
// keeps per particle beside the shells, which the caller holds.  Two models,
// chosen once from a recording's header in ModelState::create:
//   RadialState  radial shells: nothing beside the shells
//   CellState    orientation-resolved cells: node temperatures and the
//                orientation quaternion per particle
// Everything the replay does that depends on the model is here: the state's
// values taken over, the contact directions, the recorded rotations, a
// re-assignment moving a particle's own values, and the model's dump columns
// (the MODEL group of hearth_outputs.def's HEARTH_DUMP entries).
#ifndef HEARTH_MODEL_STATE_H
#define HEARTH_MODEL_STATE_H

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "hearth_bed_step.h"
#include "hearth_oriented.h"
#include "hearth_record.h"

namespace hearth {

class ModelState {
 public:
  // The model of a recording's header `h`, with the values of state `s`
  // beside the shells (refused when they do not belong to that model).
  static ModelState *create(const ThermalModel &m, const ContactsHeader &h, const ShellState &s);
  virtual ~ModelState() {}

  ParticleStep &step() { return *step_; }
  // whether the bed step reads the contacts' directions (then recorded)
  virtual bool directions() const { return false; }
  // slot i's values beside the shells into p (nodes, q)
  virtual void views(size_t, BedParticle &p) { p.nodes = p.q = NULL; }
  // every slot turned by the frame's recorded rotation
  virtual void turn(const ContactFrame &) {}
  // slot i's own values move to slot perm[i]
  virtual void permute(const std::vector<size_t> &) {}
  // the model's own values, exactly, into a checkpoint and back (the same
  // model and particles: the checkpoint's head says so)
  virtual void save(BinaryFile &) const {}
  virtual void load(BinaryFile &) {}

  // The dump columns of the model: the shells f_ID_shells[1..N] (core
  // first), then the model's own; and their values for a particle.
  void dump_header(FILE *fp, const std::string &fix_id, int nshells) const {
    for (int k = 1; k <= nshells; k++) std::fprintf(fp, " f_%s_shells[%d]", fix_id.c_str(), k);
    own_header(fp, fix_id);
  }
  void dump_values(FILE *fp, size_t i, const double *shells, int nshells) const {
    for (int k = 0; k < nshells; k++) std::fprintf(fp, " %.15g", shells[k]);
    own_values(fp, i);
  }

 protected:
  explicit ModelState(ParticleStep *step) : step_(step) {}
  virtual void own_header(FILE *, const std::string &) const {}
  virtual void own_values(FILE *, size_t) const {}
  std::unique_ptr<ParticleStep> step_;
};

// Radial shells: the shells are all the state.
class RadialState : public ModelState {
 public:
  RadialState(const ThermalModel &m, const ShellState &s) : ModelState(new RadialStep(m)) {
    if (s.nodes > 0) throw RecordError("the state has cells, the recording has none");
  }
};

// Orientation-resolved cells: per slot the node temperatures and the
// orientation (body to space); the conduction inside at the recorded interval.
class CellState : public ModelState {
 public:
  CellState(const ThermalModel &m, const ContactsHeader &h, const ShellState &s)
      : ModelState(new CellStep(m, h.ncells, h.ncell_shells)) {
    nodes_ = cells().nodes();
    if (s.nodes != nodes_)
      throw RecordError("the state has " + std::to_string(s.nodes) +
                        " nodes per particle, the "
                        "recording's cells " +
                        std::to_string(nodes_));
    cellT_ = s.cellT;
    q_ = s.q;
    cells().interval = h.conduct_interval;
    cells().last_conduct = s.last_conduct_step;
  }
  bool directions() const { return true; }
  void views(size_t i, BedParticle &p) {
    p.nodes = &cellT_[i * nodes_];
    p.q = &q_[4 * i];
  }
  void turn(const ContactFrame &fr) {
    const size_t N = q_.size() / 4;
    for (size_t i = 0; i < N; i++) {
      const double turn[3] = {fr.turn[3 * i], fr.turn[3 * i + 1], fr.turn[3 * i + 2]};
      quat_advance(&q_[4 * i], turn, 1.0);
    }
  }
  // a particle's cells and orientation are its own
  void permute(const std::vector<size_t> &perm) {
    std::vector<double> cellT(cellT_.size()), q(q_.size());
    for (size_t i = 0; i < perm.size(); i++) {
      std::copy(&cellT_[i * nodes_], &cellT_[i * nodes_] + nodes_, &cellT[perm[i] * nodes_]);
      std::copy(&q_[4 * i], &q_[4 * i] + 4, &q[4 * perm[i]]);
    }
    cellT_.swap(cellT);
    q_.swap(q);
  }
  void save(BinaryFile &f) const {
    f.put<int64_t>(cells().last_conduct);
    f.put_vector(cellT_);
    f.put_vector(q_);
  }
  void load(BinaryFile &f) {
    cells().last_conduct = f.get<int64_t>();
    f.get_vector(cellT_, cellT_.size());
    f.get_vector(q_, q_.size());
  }

 protected:
  // the surface shell's cells and the quaternion (postprocess/layout.py
  // cell_columns, as the deck dumps them)
  void own_header(FILE *fp, const std::string &fix_id) const {
    const int surface = cells().surface();
    for (int c = 0; c < cells().cells(); c++)
      std::fprintf(fp, " f_%s_cells[%d]", fix_id.c_str(), surface + c + 1);
    for (int k = 1; k <= 4; k++) std::fprintf(fp, " f_%s_orientation[%d]", fix_id.c_str(), k);
  }
  void own_values(FILE *fp, size_t i) const {
    const double *cell = &cellT_[i * nodes_ + cells().surface()];
    for (int c = 0; c < cells().cells(); c++) std::fprintf(fp, " %.15g", cell[c]);
    for (int k = 0; k < 4; k++) std::fprintf(fp, " %.15g", q_[4 * i + k]);
  }

 private:
  CellStep &cells() const { return static_cast<CellStep &>(*step_); }
  int nodes_;
  std::vector<double> cellT_, q_;  // per slot: nodes_ temperatures, 4 quaternion values
};

// The state's cells on another partition: n_cs_old outer shells of n_old
// cells each to n_cs_new <= n_cs_old outer shells of n_new cells, the inner
// shells one node each.  A shell whose cells are regridded (another count) or
// merged into one node (an inner shell now) takes its cells' value, so it
// must be uniform over them (to 1e-9 K; a case's start at t = 0), as only
// then is that exact: a hot spot has no exact image on other cells.  A shell
// that keeps its cells keeps them as they are.  `path` names the state in
// the error, `option` the option asking for it.
inline void regrid_cells(ShellState &s, int n_cs_old, int n_old, int n_cs_new, int n_new,
                         const std::string &path, const std::string &option = "--cells") {
  const int n_r = s.nshells, k0_old = n_r - n_cs_old, k0_new = n_r - n_cs_new;
  if (s.nodes != k0_old + n_cs_old * n_old)
    throw RecordError(path + ": " + std::to_string(s.nodes) + " nodes per particle, not the " +
                      std::to_string(k0_old + n_cs_old * n_old) + " of the recording's cells");
  if (n_cs_new > n_cs_old || n_cs_new < 1)
    throw RecordError(option + ": the shells with cells must be 1 to the recording's " +
                      std::to_string(n_cs_old) + ", got " + std::to_string(n_cs_new));
  const int nodes = k0_new + n_cs_new * n_new;
  const size_t natoms = s.tags.size();
  std::vector<double> T(natoms * nodes);
  for (size_t i = 0; i < natoms; i++) {
    const double *from = &s.cellT[i * s.nodes];
    double *to = &T[i * nodes];
    for (int k = 0; k < n_r; k++) {
      if (k < k0_old) {  // one node before and after
        to[k] = from[k];
        continue;
      }
      const double *shell = from + k0_old + (k - k0_old) * n_old;
      double *into = k < k0_new ? to + k : to + k0_new + (k - k0_new) * n_new;
      if (k >= k0_new && n_new == n_old) {  // keeps its cells
        std::copy(shell, shell + n_old, into);
        continue;
      }
      const auto range = std::minmax_element(shell, shell + n_old);
      if (*range.second - *range.first > 1e-9)
        throw RecordError(path + ": particle " + std::to_string(s.tags[i]) + ", shell " +
                          std::to_string(k + 1) + " of " + std::to_string(n_r) +
                          ": its cells differ by " + std::to_string(*range.second - *range.first) +
                          " K; " + option +
                          " regrids only a state uniform over each shell "
                          "(a case's start at t = 0)");
      std::fill(into, into + (k < k0_new ? 1 : n_new), shell[0]);
    }
  }
  s.nodes = nodes;
  s.cellT.swap(T);
}

inline ModelState *ModelState::create(const ThermalModel &m, const ContactsHeader &h,
                                      const ShellState &s) {
  if (h.ncells > 0) return new CellState(m, h, s);
  return new RadialState(m, s);
}

}  // namespace hearth

#endif
