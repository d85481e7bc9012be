// Which recorded history each particle follows in the next cycle of the
// window: one function per assignment strategy of hearth-replay.  Each
// returns perm, the particle now in slot i taking slot perm[i]'s history.
// Measured against coupled runs in cases/validation/VALIDATION.md.
#ifndef HEARTH_REPLAY_ASSIGNMENT_H
#define HEARTH_REPLAY_ASSIGNMENT_H

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "hearth_assignment.h"

namespace hearth_replay {

typedef std::vector<size_t> Permutation;

inline Permutation identity(size_t N) {
  Permutation p(N);
  for (size_t i = 0; i < N; i++) p[i] = i;
  return p;
}

// Slots ordered by descending key (stable: equal keys keep slot order).
inline Permutation by_descending(const std::vector<double> &key) {
  Permutation order = identity(key.size());
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key[a] > key[b]; });
  return order;
}

// Keys standardised to mean 0, standard deviation 1 (all equal: 0).
inline std::vector<double> standardised(std::vector<double> key) {
  double mean = 0.0, var = 0.0;
  for (size_t i = 0; i < key.size(); i++) mean += key[i];
  mean /= key.size();
  for (size_t i = 0; i < key.size(); i++) var += (key[i] - mean) * (key[i] - mean);
  const double sd = std::sqrt(var / key.size());
  for (size_t i = 0; i < key.size(); i++) key[i] = sd > 0.0 ? (key[i] - mean) / sd : 0.0;
  return key;
}

// --mix: a random permutation.
inline Permutation assign_mixed(size_t N, std::mt19937_64 &rng) {
  Permutation perm = identity(N);
  std::shuffle(perm.begin(), perm.end(), rng);
  return perm;
}

// --match: the particle with the k-th highest key takes the history of the
// slot that had the k-th highest at the window's start (slot_rank_order).
inline Permutation assign_matched(const std::vector<double> &key,
                                  const Permutation &slot_rank_order) {
  const Permutation by_T = by_descending(key);
  Permutation perm(key.size());
  for (size_t r = 0; r < key.size(); r++) perm[by_T[r]] = slot_rank_order[r];
  return perm;
}

// --stitch: the one least-squares assignment of window ends to window
// starts (computed once, min_cost_assignment of the squared distances).
inline Permutation assign_stitched(const Permutation &stitch) { return stitch; }

// --stitch --spread L: a perturb-and-MAP sample of P(i -> j) ~ exp(-d_ij^2 /
// (2 L^2)) among permutations (d in diameters; stitch_cost = d^2): the
// minimum-cost assignment of Gumbel-perturbed costs.
inline Permutation assign_spread(const std::vector<double> &stitch_cost, size_t N, double spread,
                                 std::mt19937_64 &rng) {
  std::vector<double> cost(stitch_cost);
  std::uniform_real_distribution<double> U(1e-300, 1.0);
  const double s = 0.5 / (spread * spread);
  for (size_t k = 0; k < cost.size(); k++) cost[k] = s * cost[k] + std::log(-std::log(U(rng)));
  return hearth::min_cost_assignment(cost, N);
}

// --stitch --match: nearest in place (diameters) and in standardised
// temperature together, one diameter ~ one standard deviation.
inline Permutation assign_stitched_matched(const std::vector<double> &stitch_cost,
                                           const std::vector<double> &z,
                                           const std::vector<double> &slot_start_z) {
  const size_t N = z.size();
  std::vector<double> cost(stitch_cost);
  for (size_t i = 0; i < N; i++)
    for (size_t j = 0; j < N; j++) {
      const double dz = z[i] - slot_start_z[j];
      cost[i * N + j] += dz * dz;
    }
  return hearth::min_cost_assignment(cost, N);
}

}  // namespace hearth_replay

#endif
