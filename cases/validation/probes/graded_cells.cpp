// A probe (issue #28): does the interior of an orientation-resolved particle
// need as many cells per shell as its surface?  One POM sphere at rest on a
// floor at 343.15 K for 600 s, the same surface cells and the same gas-layer
// footprint (hearth_footprint.h) in every variant; only the interior differs:
//
//   uniform      every shell has the surface's cell count (fix heat/shells cells C)
//   graded P     shell k about C (m_k / m_surface)^P cells (P = 2: cells of equal
//                size), coupled radially through the overlap of the two zonal
//                partitions' cells (exact solid angles of latitude-longitude boxes)
//   core K       the inner K shells one node each (fix heat/shells cell_shells N - K)
//
// A stand-alone program on the plugin's physics headers, not the fix: the
// contact is fixed (H = 0.0154 W/K, 2 % of it solid, sin theta_c = 0.01), the
// loss 6.67e-3 W/K spread over the surface; sources every 3 ms (backward
// Euler, in series with the half cell), conduction every 30 ms (explicit,
// sub-stepped as hearth_oriented.h).  It compares variants with one another;
// the fix's own resting sphere is cases/validation/orientation.py.
//
//   g++ -O2 -std=c++17 -I liggghts_plugin/physics cases/validation/probes/graded_cells.cpp \
//       -o /tmp/graded_cells
//   /tmp/graded_cells 192 uniform;  /tmp/graded_cells 192 graded 2;  /tmp/graded_cells 192 core 1
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "hearth_footprint.h"
#include "hearth_oriented.h"

using namespace hearth;

namespace {

// POM (cases/parameters.py POM), the paper's 20 mm sphere, 10 shells.
const double kRadius = 0.01, kDensity = 1420.0, kCp = 1460.0, kLambda = 0.292;
const int kShells = 10;
const double kFloor = 343.15, kAmbient = 298.15, kH = 0.0154, kSolidShare = 0.02;
const double kSinContact = 0.01, kLoss = 6.67e-3, kSeconds = 600.0, kSourceDt = 0.003;
const int kConductEvery = 10;

double arc_overlap(double a, double wa, double b, double wb) {
  double total = 0.0;
  for (int k = -1; k <= 1; k++) {
    const double lo = std::max(a, b + 2.0 * kPi * k), hi = std::min(a + wa, b + wb + 2.0 * kPi * k);
    if (hi > lo) total += hi - lo;
  }
  return std::min(total, std::min(wa, wb));
}

// A zonal cell as a latitude-longitude box: colatitudes t0..t1, azimuths p0..p0 + w.
struct Box {
  double t0, t1, p0, w;
};

std::vector<Box> boxes(const SphereCells &c) {
  std::vector<Box> b(c.size());
  const std::vector<int> &m = c.zone_cells(), &first = c.zone_first();
  for (size_t z = 0; z < m.size(); z++)
    for (int s = 0; s < m[z]; s++)
      b[first[z] + s] = {c.zone_limits()[z], c.zone_limits()[z + 1],
                         m[z] > 1 ? c.zone_offsets()[z] + s * 2.0 * kPi / m[z] : 0.0,
                         2.0 * kPi / m[z]};
  return b;
}

// Solid angle two boxes share [sr].
double overlap(const Box &a, const Box &b) {
  const double lo = std::max(a.t0, b.t0), hi = std::min(a.t1, b.t1);
  return hi <= lo ? 0.0 : (std::cos(lo) - std::cos(hi)) * arc_overlap(a.p0, a.w, b.p0, b.w);
}

struct Network {
  std::vector<int> first, count;
  std::vector<int> a, b;
  std::vector<double> g, inv_C;
  int nodes = 0;
  double C_surface = 0.0, R_half = 0.0, limit = 1e300;
};

Network build(int n_surface, const char *variant, double value) {
  Network net;
  const double dr = kRadius / kShells, mass = kDensity * 4.0 / 3.0 * kPi * std::pow(kRadius, 3);
  std::vector<std::unique_ptr<SphereCells>> shells;
  for (int k = 0; k < kShells; k++) {
    const double ratio = (k + 0.5) / (kShells - 0.5);
    int n = n_surface;
    if (!std::strcmp(variant, "graded") && k < kShells - 1)
      n = std::max(1, static_cast<int>(std::lround(n_surface * std::pow(ratio, value))));
    if (!std::strcmp(variant, "core") && k < value) n = 1;
    if (n == 3) n = 4;  // the partition has no 3
    shells.emplace_back(new SphereCells(n));
    net.first.push_back(net.nodes);
    net.count.push_back(n);
    net.nodes += n;
  }
  std::vector<double> C(net.nodes);
  for (int k = 0; k < kShells; k++)
    for (int c = 0; c < net.count[k]; c++)
      C[net.first[k] + c] = mass * kCp * shell_volume_fraction(k, kShells) / net.count[k];
  for (int k = 0; k + 1 < kShells;
       k++) {  // radially: the shell's conductance by shared solid angle
    const double G = shell_conductance(k, kShells, kRadius, kLambda);
    const std::vector<Box> in = boxes(*shells[k]), out = boxes(*shells[k + 1]);
    for (size_t i = 0; i < in.size(); i++)
      for (size_t j = 0; j < out.size(); j++) {
        const double omega = overlap(in[i], out[j]);
        if (omega < 1e-14) continue;
        net.a.push_back(net.first[k] + i);
        net.b.push_back(net.first[k + 1] + j);
        net.g.push_back(G * omega / (4.0 * kPi));
      }
  }
  for (int k = 0; k < kShells; k++)  // tangentially, as hearth_oriented.h
    for (int c = 0; c < net.count[k] && net.count[k] > 1; c++)
      for (const CellFace &f : shells[k]->faces(c))
        if (f.other > c) {
          net.a.push_back(net.first[k] + c);
          net.b.push_back(net.first[k] + f.other);
          net.g.push_back(kLambda * dr * f.edge / f.distance);
        }
  std::vector<double> g_sum(net.nodes, 0.0);
  for (size_t l = 0; l < net.g.size(); l++) {
    g_sum[net.a[l]] += net.g[l];
    g_sum[net.b[l]] += net.g[l];
  }
  net.inv_C.resize(net.nodes);
  for (int i = 0; i < net.nodes; i++) {
    net.inv_C[i] = 1.0 / C[i];
    if (g_sum[i] > 0.0) net.limit = std::min(net.limit, C[i] / g_sum[i]);
  }
  net.C_surface = C[net.first[kShells - 1]];
  net.R_half = n_surface * (1.0 / ((kShells - 0.5) * dr) - 1.0 / kRadius) / (4.0 * kPi * kLambda);
  return net;
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: graded_cells CELLS uniform|graded P|core K\n");
    return 2;
  }
  const int n = std::atoi(argv[1]);
  const char *variant = argv[2];
  const double value = argc > 3 ? std::atof(argv[3]) : 0.0;
  const Network net = build(n, variant, value);
  SphereCells surface(n);
  Footprint footprint(surface);
  std::vector<double> share(n);
  const double down[3] = {0.0, 0.0, -1.0};
  footprint.touching_weights(down, kSinContact, 0.0, share.data());  // a flat floor
  const int contact = surface.cell_of(0, 0, -1), top = surface.cell_of(0, 0, 1);
  const int s0 = net.first[kShells - 1];
  std::vector<double> T(net.nodes, kAmbient), dQ(net.nodes);
  const int updates = static_cast<int>(kSeconds / kSourceDt + 0.5);
  const double conduct_dt = kConductEvery * kSourceDt;
  const int substeps =
      std::max(1, static_cast<int>(std::ceil(conduct_dt / (kStabilityMargin * net.limit))));
  double heat = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int u = 1; u <= updates; u++) {
    for (int c = 0; c < n; c++) {
      const double g_floor =
          kH * ((1.0 - kSolidShare) * share[c] + (c == contact ? kSolidShare : 0.0));
      double g = g_floor + kLoss / n, s = g_floor * kFloor + kLoss / n * kAmbient;
      const double scale = 1.0 / (1.0 + g * net.R_half);
      g *= scale;
      s *= scale;
      double &Tc = T[s0 + c];
      Tc = (net.C_surface * Tc + kSourceDt * s) / (net.C_surface + kSourceDt * g);
      heat += g_floor * scale * (kFloor - Tc) * kSourceDt;
    }
    if (u % kConductEvery) continue;
    const double h = conduct_dt / substeps;
    for (int sub = 0; sub < substeps; sub++) {
      std::fill(dQ.begin(), dQ.end(), 0.0);
      for (size_t l = 0; l < net.g.size(); l++) {
        const double flow = net.g[l] * (T[net.b[l]] - T[net.a[l]]);
        dQ[net.a[l]] += flow;
        dQ[net.b[l]] -= flow;
      }
      for (int i = 0; i < net.nodes; i++) T[i] += h * net.inv_C[i] * dQ[i];
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double mean = 0.0;
  for (int c = 0; c < n; c++) mean += T[s0 + c] / n;
  std::printf(
      "cells %4d %-7s %-4g nodes %5d links %6zu substeps %d | surface mean %.3f K, top %.3f K, "
      "contact %.3f K, floor heat %.2f J | %.2f s\n",
      n, variant, value, net.nodes, net.g.size(), substeps, mean, T[s0 + top], T[s0 + contact],
      heat, seconds);
  return 0;
}
