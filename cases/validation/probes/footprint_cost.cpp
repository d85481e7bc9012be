// A probe (issue #28, the cells' cost): where does Footprint::touching_weights
// spend its time in a coupled run?  The coupled bench's profile puts 38 % of
// the plugin's time there, most of it on loads of its table.  This program
// makes the bed's worth of touching contacts (2,700: 606 particles, about
// 4.5 contacts each; sin theta_c = 0.01-0.05; four curvatures as in the
// hearth) turn by 3 mrad per thermal update, and times one update's calls:
//
//   filling  the first pass: every bin met is integrated once
//   warm     the same paths again, the updates back to back (the table's
//            rows stay in the caches)
//   evicted  the same paths, and between updates 64 MiB of other data
//            written, as the 100 mechanics steps between two updates do
//   direct   evicted, every contact's shares made by weights() (no table)
//
// A stand-alone program on the plugin's physics headers, not the fix.
//
//   g++ -O2 -std=c++17 -I liggghts_plugin/physics cases/validation/probes/footprint_cost.cpp \
//       -o /tmp/footprint_cost
//   /tmp/footprint_cost 48;  /tmp/footprint_cost 192
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "hearth_footprint.h"

using namespace hearth;

namespace {

const int kContacts = 2700, kUpdates = 200;
const double kTurn = 3e-3;                            // rad per update
const double kKappas[4] = {0.0, 1.0, 0.0333, -0.05};  // floor, pair, outer wall, shaft

struct Contact {
  double u[3], axis[3], sin_c, kappa;
};

void normalise(double *v) {
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  for (int d = 0; d < 3; d++) v[d] /= n;
}

// u turned by angle a about the unit axis (Rodrigues)
void turn(Contact &c, double a) {
  const double *k = c.axis;
  double *u = c.u;
  const double ca = std::cos(a), sa = std::sin(a), kd = k[0] * u[0] + k[1] * u[1] + k[2] * u[2];
  const double x[3] = {k[1] * u[2] - k[2] * u[1], k[2] * u[0] - k[0] * u[2],
                       k[0] * u[1] - k[1] * u[0]};
  for (int d = 0; d < 3; d++) u[d] = u[d] * ca + x[d] * sa + k[d] * kd * (1 - ca);
  normalise(u);
}

}  // namespace

int main(int argc, char **argv) {
  const int n_c = argc > 1 ? std::atoi(argv[1]) : 48;
  SphereCells cells(n_c);
  Footprint fp(cells);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  const double lo = argc > 2 ? std::atof(argv[2]) : 0.005,
               hi = argc > 3 ? std::atof(argv[3]) : 0.02;
  std::uniform_real_distribution<double> U(lo, hi);
  std::vector<Contact> contacts(kContacts);
  for (int i = 0; i < kContacts; i++) {
    Contact &c = contacts[i];
    for (int d = 0; d < 3; d++) {
      c.u[d] = g(rng);
      c.axis[d] = g(rng);
    }
    normalise(c.u);
    normalise(c.axis);
    c.sin_c = U(rng);
    c.kappa = kKappas[i % 4];
  }
  std::vector<double> w(static_cast<size_t>(n_c) * kContacts);
  std::vector<char> other(size_t(64) << 20, 1);
  double checksum = 0.0;
  const std::vector<Contact> start = contacts;
  const char *modes[4] = {"filling", "warm", "evicted", "direct"};
  for (int mode = 0; mode < 4; mode++) {
    contacts = start;  // the same paths again: after "filling" every bin is in the table
    double seconds = 0.0;
    const int updates = mode == 3 ? kUpdates / 10 : kUpdates;
    for (int up = 0; up < updates; up++) {
      if (mode > 1)  // the mechanics between two updates
        for (size_t b = 0; b < other.size(); b += 64) other[b] = static_cast<char>(other[b] + 1);
      const auto t0 = std::chrono::steady_clock::now();
      for (int i = 0; i < kContacts; i++) {
        Contact &c = contacts[i];
        double *wi = &w[static_cast<size_t>(i) * n_c];
        if (mode < 3)
          fp.touching_weights(c.u, c.sin_c, c.kappa, wi);
        else
          fp.weights(c.u, c.sin_c, c.kappa, wi);
        checksum += wi[i % n_c];
      }
      const auto t1 = std::chrono::steady_clock::now();
      seconds += std::chrono::duration<double>(t1 - t0).count();
      for (Contact &c : contacts) turn(c, kTurn);
    }
    std::printf("%d cells, %-8s %7.3f us per contact (%d contacts x %d updates), table %zu bins\n",
                n_c, modes[mode], 1e6 * seconds / (double(kContacts) * updates), kContacts, updates,
                fp.memo_size());
  }
  std::printf("checksum %.6f\n", checksum);
  return 0;
}
