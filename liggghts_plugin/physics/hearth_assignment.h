// Minimum-cost perfect assignment (the replay's trajectory stitching).
#ifndef HEARTH_ASSIGNMENT_H
#define HEARTH_ASSIGNMENT_H

#include <cstddef>
#include <limits>
#include <vector>

namespace hearth {

// Minimum-cost perfect assignment of rows to columns of the N x N matrix
// `cost` (row-major): the shortest-augmenting-path Hungarian method with dual
// potentials, O(N^3).  Returns col[i], the column of row i.
inline std::vector<size_t> min_cost_assignment(const std::vector<double> &cost, size_t N) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(N + 1, 0.0), v(N + 1, 0.0);  // potentials (1-based, 0: virtual)
  std::vector<size_t> row_of(N + 1, 0), prev(N + 1, 0);
  for (size_t i = 1; i <= N; i++) {
    row_of[0] = i;
    size_t j0 = 0;
    std::vector<double> slack(N + 1, inf);
    std::vector<char> done(N + 1, 0);
    do {
      done[j0] = 1;
      const size_t i0 = row_of[j0];
      double delta = inf;
      size_t j1 = 0;
      for (size_t j = 1; j <= N; j++) {
        if (done[j]) continue;
        const double reduced = cost[(i0 - 1) * N + (j - 1)] - u[i0] - v[j];
        if (reduced < slack[j]) {
          slack[j] = reduced;
          prev[j] = j0;
        }
        if (slack[j] < delta) {
          delta = slack[j];
          j1 = j;
        }
      }
      for (size_t j = 0; j <= N; j++) {
        if (done[j]) {
          u[row_of[j]] += delta;
          v[j] -= delta;
        } else {
          slack[j] -= delta;
        }
      }
      j0 = j1;
    } while (row_of[j0] != 0);
    do {  // augment along the path
      const size_t j1 = prev[j0];
      row_of[j0] = row_of[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<size_t> col(N);
  for (size_t j = 1; j <= N; j++) col[row_of[j] - 1] = j - 1;
  return col;
}

}  // namespace hearth

#endif
