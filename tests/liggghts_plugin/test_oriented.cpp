// Orientation-resolved particles: quaternions and the cell step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "hearth_oriented.h"

using namespace hearth;

namespace {
// A 20 mm POM sphere (Table 1).
const double kR = 0.01, kLambda = 0.292, kCp = 1460.0;
const double kMass = 1420.0 * 4.0 / 3.0 * kPi * kR * kR * kR;
}  // namespace

TEST(Quaternion, QuarterTurnAboutZTakesXToY) {
  double q[4] = {1, 0, 0, 0};
  const double omega[3] = {0, 0, kPi / 2};
  quat_advance(q, omega, 1.0);
  const double x[3] = {1, 0, 0};
  double v[3], back[3];
  body_to_space(q, x, v);
  EXPECT_NEAR(v[0], 0.0, 1e-15);
  EXPECT_NEAR(v[1], 1.0, 1e-15);
  EXPECT_NEAR(v[2], 0.0, 1e-15);
  space_to_body(q, v, back);
  for (int k = 0; k < 3; k++) EXPECT_NEAR(back[k], x[k], 1e-15);
}

// A sphere rolled through one circumference (omega = v / R about y for
// 2 pi R / v) comes back to its starting orientation.
TEST(Quaternion, RollingOneCircumferenceReturns) {
  double q[4] = {std::cos(0.3), std::sin(0.3) * 0.6, 0.0, std::sin(0.3) * 0.8};
  const double q0[4] = {q[0], q[1], q[2], q[3]};
  const double v = 0.1, dt = 3e-5;
  const int steps = static_cast<int>(std::round(2 * kPi * kR / v / dt));
  const double omega[3] = {0, 2 * kPi / (steps * dt), 0};  // exactly one turn in `steps`
  for (int s = 0; s < steps; s++) quat_advance(q, omega, dt);
  // q and -q are the same orientation: one full turn gives -q0
  double dot = 0.0;
  for (int k = 0; k < 4; k++) dot += q[k] * q0[k];
  EXPECT_NEAR(std::fabs(dot), 1.0, 1e-10);
}

// Cells of a shell at one temperature with equal sources: the radial model.
TEST(OrientedStep, UniformCellsAreTheRadialModel) {
  const int n_r = 10, n_c = 48;
  SphereCells cells(n_c);
  OrientedProperties p;
  oriented_properties(cells, n_r, n_r, kR, kMass, kCp, kLambda, p);
  std::vector<double> T(n_r * n_c, 298.15), work(n_r * n_c), Tr(n_r, 298.15), rw(4 * n_r);
  std::vector<double> C(n_r), G(n_r - 1);
  for (int k = 0; k < n_r; k++) C[k] = kMass * kCp * shell_volume_fraction(k, n_r);
  for (int k = 0; k < n_r - 1; k++) G[k] = shell_conductance(k, n_r, kR, kLambda);
  const double H = 0.02, T_f = 343.15, dt = 0.003;  // 0.02 W/K over the whole surface
  SurfaceSources src;
  src.reset(n_c);
  for (int c = 0; c < n_c; c++) {
    src.g[c] = H / n_c;
    src.s[c] = H / n_c * T_f;
  }
  double E = 0.0;
  for (int s = 0; s < 20000; s++) {  // 60 s
    double hg, hq;
    std::vector<double> T_dt(n_c, 0.0);
    oriented_step(p, src, dt, T.data(), work.data(), T_dt.data());
    oriented_source_heat(src, n_c, dt, T_dt.data(), hg, hq);
    E += hg + hq;
    shell_implicit_step(n_r, dt, C.data(), G.data(), H, H * T_f, 0.0, Tr.data(), rw.data());
  }
  double stored = 0.0;
  for (int k = 0; k < n_r; k++) {
    for (int c = 0; c < n_c; c++) {
      EXPECT_NEAR(T[k * n_c + c], T[k * n_c], 1e-9);  // stays uniform
      stored += p.C[k] * (T[k * n_c + c] - 298.15);
    }
    // forward against backward Euler: O(dt) apart
    EXPECT_NEAR(shell_mean(p, T.data(), k), Tr[k], 2e-3) << "shell " << k;
  }
  EXPECT_NEAR(stored, E, 1e-9 * E);
  EXPECT_GT(Tr[n_r - 1], 305.0);
}

// Heat into one surface cell: it spreads, the energy is what entered, no
// temperature leaves the range of the initial value and the source; with
// lambda x 1000 the step is split into sub-steps and stays bounded.
TEST(OrientedStep, OneCellHeatedSpreadsAndConserves) {
  for (double factor : {1.0, 1000.0}) {
    const int n_r = 6, n_c = 96;
    SphereCells cells(n_c);
    OrientedProperties p;
    oriented_properties(cells, n_r, n_r, kR, kMass, kCp, kLambda * factor, p);
    std::vector<double> T(n_r * n_c, 298.15), work(n_r * n_c);
    SurfaceSources src;
    src.reset(n_c);
    const int hot = cells.cell_of(0, 0, -1);
    src.g[hot] = 0.02;
    src.s[hot] = 0.02 * 343.15;
    src.q[5] = 1e-3;  // and an explicit 1 mW elsewhere
    const double dt = 0.003;
    EXPECT_EQ(oriented_substeps(p, dt) > 1, factor > 1.0);
    double E = 0.0;
    for (int s = 0; s < 10000; s++) {
      double hg, hq;
      std::vector<double> T_dt(n_c, 0.0);
      oriented_step(p, src, dt, T.data(), work.data(), T_dt.data());
      oriented_source_heat(src, n_c, dt, T_dt.data(), hg, hq);
      E += hg + hq;
    }
    double stored = 0.0, lo = 1e9, hi = -1e9;
    for (int i = 0; i < n_r * n_c; i++) {
      stored += p.C[i / n_c] * (T[i] - 298.15);
      lo = std::fmin(lo, T[i]);
      hi = std::fmax(hi, T[i]);
    }
    EXPECT_NEAR(stored, E, 1e-9 * std::fabs(E));
    EXPECT_GE(lo, 298.15 - 1e-9);
    EXPECT_LE(hi, 343.15);
    const double *top = T.data() + (n_r - 1) * n_c;
    if (factor == 1.0) {
      EXPECT_GT(top[hot] - top[cells.cell_of(0, 0, 1)], 10.0);  // POM: the far side stays cold
    } else {
      EXPECT_LT(hi - lo, 1.0);  // lambda x 1000: nearly uniform
    }
  }
}

// Cells in the outer shells only: still the radial model for uniform
// sources, and energy-conserving for a hot spot, whatever the split.
TEST(OrientedStep, CellsInTheOuterShellsOnly) {
  const int n_r = 10, n_c = 48;
  SphereCells cells(n_c);
  const double H = 0.02, T_f = 343.15, dt = 0.003;
  std::vector<double> C(n_r), G(n_r - 1), Tr(n_r, 298.15), rw(4 * n_r);
  for (int k = 0; k < n_r; k++) C[k] = kMass * kCp * shell_volume_fraction(k, n_r);
  for (int k = 0; k < n_r - 1; k++) G[k] = shell_conductance(k, n_r, kR, kLambda);
  for (int s = 0; s < 20000; s++)
    shell_implicit_step(n_r, dt, C.data(), G.data(), H, H * T_f, 0.0, Tr.data(), rw.data());
  for (int n_cs : {1, 3, 9}) {
    OrientedProperties p;
    oriented_properties(cells, n_r, n_cs, kR, kMass, kCp, kLambda, p);
    ASSERT_EQ(p.nodes(), (n_r - n_cs) + n_cs * n_c);
    std::vector<double> T(p.nodes(), 298.15), work(p.nodes()), T_dt(n_c);
    SurfaceSources src;
    src.reset(n_c);
    for (int c = 0; c < n_c; c++) {
      src.g[c] = H / n_c;
      src.s[c] = H / n_c * T_f;
    }
    for (int s = 0; s < 20000; s++) oriented_step(p, src, dt, T.data(), work.data(), T_dt.data());
    for (int k = 0; k < n_r; k++)
      EXPECT_NEAR(shell_mean(p, T.data(), k), Tr[k], 2e-3) << n_cs << " " << k;
    // a hot spot: the heat that entered is what is stored
    std::vector<double> U(p.nodes(), 298.15);
    src.reset(n_c);
    src.g[7] = 0.02;
    src.s[7] = 0.02 * T_f;
    const double E0 = oriented_energy(p, U.data());
    double heat = 0.0;
    for (int s = 0; s < 5000; s++) {
      std::fill(T_dt.begin(), T_dt.end(), 0.0);
      oriented_step(p, src, dt, U.data(), work.data(), T_dt.data());
      double hg, hq;
      oriented_source_heat(src, n_c, dt, T_dt.data(), hg, hq);
      heat += hg + hq;
    }
    EXPECT_NEAR(oriented_energy(p, U.data()) - E0, heat, 1e-9 * heat);
    EXPECT_GT(U[p.surface(7)] - U[p.surface(cells.cell_of(-cells.centre(7)[0], -cells.centre(7)[1],
                                                          -cells.centre(7)[2]))],
              5.0);
  }
}

// The conduction run every N source steps over N dt (fix heat/shells
// cell_every): a hot spot's field stays within 0.1 K
// of conducting every step, and the heat stays what entered. Dropping the
// lagged time (conducting over dt) would leave the contact cell tens of
// kelvin hotter.
TEST(OrientedStep, ConductionEveryTenStepsFollowsEveryStep) {
  const int n_r = 10, n_c = 48;
  SphereCells cells(n_c);
  OrientedProperties p;
  oriented_properties(cells, n_r, n_r, kR, kMass, kCp, kLambda, p);
  SurfaceSources src;
  src.reset(n_c);
  const int hot = cells.cell_of(0, 0, -1), top = cells.cell_of(0, 0, 1);
  src.g[hot] = 0.0154;
  src.s[hot] = 0.0154 * 343.15;
  const double dt = 0.003;
  std::vector<double> A(p.nodes(), 298.15), B(p.nodes(), 298.15), work(p.nodes()), T_dt(n_c);
  double heat = 0.0, worst = 0.0;
  for (int s = 1; s <= 200000; s++) {  // 600 s
    oriented_step(p, src, dt, A.data(), work.data(), T_dt.data());
    std::fill(T_dt.begin(), T_dt.end(), 0.0);
    oriented_source_step(p, src, dt, B.data(), T_dt.data());
    double hg, hq;
    oriented_source_heat(src, n_c, dt, T_dt.data(), hg, hq);
    heat += hg + hq;
    if (s % 10 == 0) {
      oriented_conduct(p, 10 * dt, B.data(), work.data());
      for (int c : {hot, top})
        worst = std::fmax(worst, std::fabs(A[p.surface(c)] - B[p.surface(c)]));
    }
  }
  EXPECT_LT(worst, 0.1);  // measured 0.057 K (the contact cell)
  EXPECT_NEAR(oriented_energy(p, B.data()) -
                  oriented_energy(p, std::vector<double>(p.nodes(), 298.15).data()),
              heat, 1e-9 * heat);
  EXPECT_GT(A[p.surface(hot)] - A[p.surface(top)], 20.0);
}

// The conduction gathers each node's links (in_first / in_other / in_g) in
// the order of the link list: the very sums, to the bit, of adding each
// link's flow to both its ends, for every cell count and split; and each
// node's gathered conductance is its share of the list's.
TEST(OrientedStep, GatheredConductionIsTheLinkListsToTheBit) {
  const int n_r = 10;
  for (int n_c : {12, 48, 192})
    for (int n_cs : {1, 9, 10}) {
      SphereCells cells(n_c);
      OrientedProperties p;
      oriented_properties(cells, n_r, n_cs, kR, kMass, kCp, kLambda, p);
      ASSERT_EQ(p.in_first.back(), static_cast<int>(2 * p.link_g.size()));
      std::vector<double> T(p.nodes()), ref(p.nodes()), work(p.nodes()), dQ(p.nodes());
      unsigned state = 12345u;
      for (int i = 0; i < p.nodes(); i++) {  // a rough field: every link carries heat
        state = state * 1103515245u + 12345u;
        T[i] = ref[i] = 298.15 + 40.0 * ((state >> 8) & 0xffff) / 65535.0;
      }
      const double dt = 0.03;
      oriented_conduct(p, dt, T.data(), work.data());
      // the reference: each link's flow added to one end and taken from the other
      const int nsub = oriented_substeps(p, dt);
      const double h = dt / nsub;
      for (int s = 0; s < nsub; s++) {
        std::fill(dQ.begin(), dQ.end(), 0.0);
        for (size_t l = 0; l < p.link_g.size(); l++) {
          const double flow = p.link_g[l] * (ref[p.link_b[l]] - ref[p.link_a[l]]);
          dQ[p.link_a[l]] += flow;
          dQ[p.link_b[l]] -= flow;
        }
        for (int i = 0; i < p.nodes(); i++) ref[i] += h * p.inv_C[i] * dQ[i];
      }
      int differ = 0;
      for (int i = 0; i < p.nodes(); i++) differ += T[i] != ref[i];
      EXPECT_EQ(differ, 0) << n_c << " cells, " << n_cs << " shells with cells";
      std::vector<double> g_list(p.nodes(), 0.0), g_gathered(p.nodes(), 0.0);
      for (size_t l = 0; l < p.link_g.size(); l++) {
        g_list[p.link_a[l]] += p.link_g[l];
        g_list[p.link_b[l]] += p.link_g[l];
      }
      for (int i = 0; i < p.nodes(); i++)
        for (int e = p.in_first[i]; e < p.in_first[i + 1]; e++) g_gathered[i] += p.in_g[e];
      for (int i = 0; i < p.nodes(); i++) EXPECT_EQ(g_gathered[i], g_list[i]) << i;
    }
}
