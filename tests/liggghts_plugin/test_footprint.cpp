// The gas layer's footprint on the surface cells (physics/hearth_footprint.h):
// shares summing to 1, the analytic band shares, against brute-force
// integration over the sphere, and the totals of eqs. 9-11 kept.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "hearth_bed_step.h"
#include "hearth_footprint.h"

using namespace hearth;

namespace {

void random_direction(std::mt19937 &rng, double *u) {
  std::normal_distribution<double> n(0.0, 1.0);
  double len = 0.0;
  for (int d = 0; d < 3; d++) {
    u[d] = n(rng);
    len += u[d] * u[d];
  }
  for (int d = 0; d < 3; d++) u[d] /= std::sqrt(len);
}

// The density per dx, (1 - x) / (x q), q = h / (r x) written out again from
// the gap h / r = x + (1 - sqrt(1 - kappa^2 sin^2 theta)) / kappa.
double brute_density(double x, double kappa) {
  const double s2 = x * (2.0 - x);
  const double gap = kappa == 0.0 ? x : x + (1.0 - std::sqrt(1.0 - kappa * kappa * s2)) / kappa;
  return (1.0 - x) / gap;
}

// Rings about u at x = 1 - cos theta, each of weight dPhi, sampled at n_phi
// azimuths (midpoints), every sample looked up: the shares, normalised.
std::vector<double> deposit_rings(const SphereCells &cells, const double *u,
                                  const std::vector<double> &x, const std::vector<double> &dphi,
                                  int n_phi) {
  // an orthonormal frame (e1, e2, u)
  double e1[3] = {1.0, 0.0, 0.0};
  if (std::fabs(u[0]) > 0.9) e1[0] = 0.0, e1[1] = 1.0;
  const double d = e1[0] * u[0] + e1[1] * u[1] + e1[2] * u[2];
  double n1 = 0.0;
  for (int k = 0; k < 3; k++) e1[k] -= d * u[k], n1 += e1[k] * e1[k];
  for (int k = 0; k < 3; k++) e1[k] /= std::sqrt(n1);
  const double e2[3] = {u[1] * e1[2] - u[2] * e1[1], u[2] * e1[0] - u[0] * e1[2],
                        u[0] * e1[1] - u[1] * e1[0]};
  std::vector<double> w(cells.size(), 0.0);
  double total = 0.0;
  for (size_t r = 0; r < x.size(); r++) {
    const double ct = 1.0 - x[r], st = std::sqrt(x[r] * (2.0 - x[r]));
    for (int k = 0; k < n_phi; k++) {
      const double phi = 2.0 * kPi * (k + 0.5) / n_phi;
      const double a = st * std::cos(phi), b = st * std::sin(phi);
      const int c =
          cells.cell_of(a * e1[0] + b * e2[0] + ct * u[0], a * e1[1] + b * e2[1] + ct * u[1],
                        a * e1[2] + b * e2[2] + ct * u[2]);
      w[c] += dphi[r];
    }
    total += dphi[r] * n_phi;
  }
  for (size_t c = 0; c < w.size(); c++) w[c] /= total;
  return w;
}

// Brute force: rings uniform in ln x from x_c to x_max (midpoints).
std::vector<double> brute_force(const SphereCells &cells, const double *u, double sin_c,
                                double kappa, int n_ring, int n_phi) {
  const double x_c = 1.0 - std::sqrt(1.0 - sin_c * sin_c);
  const double x_max = kappa > 1.0 ? 1.0 - std::sqrt(1.0 - 1.0 / (kappa * kappa)) : 1.0;
  const double y0 = std::log(x_c), y1 = std::log(x_max), dy = (y1 - y0) / n_ring;
  std::vector<double> x(n_ring), dphi(n_ring);
  for (int r = 0; r < n_ring; r++) {
    x[r] = std::exp(y0 + (r + 0.5) * dy);
    dphi[r] = brute_density(x[r], kappa) * x[r] * dy;  // dPhi = f dx = f x dy
  }
  return deposit_rings(cells, u, x, dphi, n_phi);
}

// A near contact's lens on a flat wall (q = 1) or between equal spheres (q =
// 2): density (1 - x) (1 / (q x + g_in) - 1 / (q x + g_out)) per dx, rings
// uniform in ln(x + g_in / q) from x = 0 to 1.
std::vector<double> brute_force_lens(const SphereCells &cells, const double *u, double q,
                                     double g_in, double g_out, int n_ring, int n_phi) {
  const double a = g_in / q;
  const double y0 = std::log(a), y1 = std::log(1.0 + a), dy = (y1 - y0) / n_ring;
  std::vector<double> x(n_ring), dphi(n_ring);
  for (int r = 0; r < n_ring; r++) {
    x[r] = std::exp(y0 + (r + 0.5) * dy) - a;
    const double f = (1.0 - x[r]) * (1.0 / (q * x[r] + g_in) - 1.0 / (q * x[r] + g_out));
    dphi[r] = f * (x[r] + a) * dy;
  }
  return deposit_rings(cells, u, x, dphi, n_phi);
}

}  // namespace

TEST(Footprint, SharesSumToOne) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int counts[] = {2, 4, 5, 12, 48, 192, 768};
  const double kappas[] = {0.0, 1.0, -0.0364, 0.4, 0.7, 2.0};
  for (int n : counts) {
    const SphereCells cells(n);
    Footprint fp(cells);
    std::vector<double> w(n);
    for (int trial = 0; trial < 40; trial++) {
      double u[3];
      random_direction(rng, u);
      const double sin_c = std::pow(10.0, -5.0 + 4.0 * unit(rng));
      const double kappa = kappas[trial % 6];
      fp.weights(u, sin_c, kappa, w.data());
      double sum = 0.0, lowest = 0.0;
      for (int c = 0; c < n; c++) sum += w[c], lowest = std::fmin(lowest, w[c]);
      EXPECT_NEAR(sum, 1.0, 1e-12) << n << " cells";
      EXPECT_GT(lowest, -1e-9) << n << " cells";
    }
  }
}

// Contact at the body's pole (+z): a zone's cells take (Phi(x_b) - Phi(x_a)) /
// Phi(1) between, equally; Phi(x) = ln(x / x_c) - (x - x_c) on a flat wall
// and between equal spheres.
TEST(Footprint, BandSharesAreTheAnalyticLogFormula) {
  for (int n : {12, 48, 192}) {
    const SphereCells cells(n);
    Footprint fp(cells);
    std::vector<double> w(n);
    const double u[3] = {0.0, 0.0, 1.0};
    for (double sin_c : {6.133e-3, 1e-3, 0.05}) {
      for (double kappa : {0.0, 1.0}) {
        fp.exact_weights(u, sin_c, kappa, w.data());
        const double x_c = 1.0 - std::sqrt(1.0 - sin_c * sin_c);
        const double Phi1 = std::log(1.0 / x_c) - (1.0 - x_c);
        const std::vector<double> &lim = cells.zone_limits();
        for (size_t z = 0; z + 1 < lim.size(); z++) {
          const double xa = std::fmin(1.0, std::fmax(x_c, 1.0 - std::cos(lim[z])));
          const double xb = std::fmin(1.0, std::fmax(x_c, 1.0 - std::cos(lim[z + 1])));
          const double band = (std::log(xb / xa) - (xb - xa)) / Phi1;
          const int m = cells.zone_cells()[z], first = cells.zone_first()[z];
          for (int s = 0; s < m; s++) EXPECT_NEAR(w[first + s], band / m, 1e-10) << n << " " << z;
        }
      }
    }
  }
}

// Against brute force for random directions, flat and curved walls, a
// smaller partner (kappa 2).  The brute force at 2000 x 3000 samples is itself
// within 2.4e-6 / 3.2e-6 of one at 4000 x 12000 (kappa 0 / 2), and the
// footprint within 0.8e-6 / 0.95e-6 of the finer one: the footprint's edge
// quadrature is better than 1e-6; the bound here is the coarse brute force's.
TEST(Footprint, SharesAgainstBruteForceIntegration) {
  std::mt19937 rng(11);
  const double kappas[] = {0.0, -0.0364, 0.4, 2.0};
  double worst = 0.0;
  for (int n : {12, 48}) {
    const SphereCells cells(n);
    Footprint fp(cells);
    std::vector<double> w(n);
    for (int trial = 0; trial < 4; trial++) {
      double u[3];
      random_direction(rng, u);
      const double sin_c = trial % 2 ? 6.133e-3 : 2e-2, kappa = kappas[trial];
      fp.exact_weights(u, sin_c, kappa, w.data());
      const std::vector<double> ref = brute_force(cells, u, sin_c, kappa, 2000, 3000);
      for (int c = 0; c < n; c++) {
        EXPECT_NEAR(w[c], ref[c], 1e-5) << n << " cells, cell " << c << ", kappa " << kappa;
        worst = std::fmax(worst, std::fabs(w[c] - ref[c]));
      }
    }
  }
  std::printf("largest difference against brute force: %.2e\n", worst);
}

// The near/far split of weights() (the cells near the contact by edge
// integration, the rest by per-cell Gauss rules, rescaled to the exact rest)
// against exact_weights(): over 43,000 random directions, contact radii
// sin theta_c from 1e-4 to 0.3 and six curvature ratios, the largest
// difference of a share was 5.2e-4 at 48 cells and 5.0e-4 at 192 (here, 600:
// 3.5e-4 / 1.2e-4; below 24 cells weights() is exact_weights()); the sum stays 1.
TEST(Footprint, NearFarSplitAgainstExactShares) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double kappas[] = {0.0, 1.0, -0.0364, 0.4, 0.7, 2.0};
  for (int n : {12, 48, 192}) {
    const SphereCells cells(n);
    Footprint fp(cells);
    std::vector<double> fast(n), exact(n);
    double worst = 0.0;
    for (int trial = 0; trial < 600; trial++) {
      double u[3];
      random_direction(rng, u);
      const double sin_c = std::pow(10.0, -4.0 + 3.5 * unit(rng)), kappa = kappas[trial % 6];
      fp.weights(u, sin_c, kappa, fast.data());
      fp.exact_weights(u, sin_c, kappa, exact.data());
      double sum = 0.0;
      for (int c = 0; c < n; c++) {
        sum += fast[c];
        worst = std::fmax(worst, std::fabs(fast[c] - exact[c]));
        EXPECT_GT(fast[c], -1e-9) << n << " cells";
      }
      EXPECT_NEAR(sum, 1.0, 1e-12) << n << " cells";
    }
    EXPECT_LT(worst, n < 24 ? 1e-15 : 1e-3) << n << " cells";
    std::printf("%d cells: largest share difference, near/far split - exact: %.2e\n", n, worst);
  }
}

// A contact either side of a cell vertex: the shares change continuously
// (in proportion to the distance, no jump).
TEST(Footprint, ContinuousAcrossCellEdges) {
  const SphereCells cells(48);
  Footprint fp(cells);
  std::vector<double> a(48), b(48);
  const double theta = cells.zone_limits()[2], phi = cells.zone_offsets()[2];
  for (double eps : {1e-9, 1e-6, 1e-4}) {
    const double u1[3] = {std::sin(theta - eps) * std::cos(phi + eps),
                          std::sin(theta - eps) * std::sin(phi + eps), std::cos(theta - eps)};
    const double u2[3] = {std::sin(theta + eps) * std::cos(phi - eps),
                          std::sin(theta + eps) * std::sin(phi - eps), std::cos(theta + eps)};
    fp.weights(u1, 6.133e-3, 0.0, a.data());
    fp.weights(u2, 6.133e-3, 0.0, b.data());
    for (int c = 0; c < 48; c++) EXPECT_NEAR(a[c], b[c], 50 * eps + 1e-9) << eps << " " << c;
  }
}

// All cells at one temperature: the wall's heat into the particle is the
// one-cell (radial) model's, H_c + H_g of eqs. 9-11, to O(dt), once the half
// cell between the surface and the nodes (R_half, in series with the sources)
// vanishes (a conductive particle; with it the surface temperature
// T_s = T + q R_half sees H exactly); the pair's flow exactly H (T_j - T_i).
TEST(Footprint, TotalsAreTheOneCellModels) {
  ThermalModel m;
  m.nshells = 10;
  m.lambda_gas = 0.0262;
  m.material.assign(3, Material());
  const Material pom = {0.292e6, 1465.0, 3.2e9, 0.44}, al = {236.0, 900.0, 70e9, 0.33};
  m.material[1] = pom;
  m.material[2] = al;
  const ThermalWall floor = {2, true, 343.15, 0.0};
  m.walls.push_back(floor);
  const double r = 0.01, mass = 5.948e-3;
  const ContactConductance h = m.wall_contact(1, r, 0, mass * 9.81);
  ASSERT_GT(h.a_c, 5e-5);
  CellStep step(m, 48, 10);
  step.interval = 1000000;
  std::vector<double> nodes(step.nodes(), 298.15), shells(10, 298.15);
  std::vector<double> row(flow_columns(1), 0.0);
  double q[4] = {0.9, 0.1, -0.3, 0.2};
  const double qn = std::sqrt(0.81 + 0.01 + 0.09 + 0.04);
  for (int k = 0; k < 4; k++) q[k] /= qn;
  const BedParticle p = {1, r, mass, shells.data(), nodes.data(), q, row.data()};
  const BedWallContact c = {0, 0, h, {0.2, -0.1, -1.0}};
  EnergyLedger ledger(1);
  step.begin(1, 1, 1e-7);
  const double dt = 1e-7;
  step.particle_step(0, p, dt, &c, 1, NULL, NULL, 0.0, ledger);
  const double expected = h.total() * (343.15 - 298.15) * dt;
  // to the series factor 1 / (1 + G R_half), 1 - 4e-6 at the contact cell here
  EXPECT_NEAR(ledger.wall[0] / expected, 1.0, 1e-5);
  EXPECT_NEAR(ledger.slot[EnergyLedger::WALL_GAS] / (h.gas * 45.0 * dt), 1.0, 1e-5);
  EXPECT_NEAR(ledger.slot[EnergyLedger::STORED], ledger.wall[0], 1e-12);  // round-off of C T
  // the gas part spread: no cell takes it all, the contact cell the most
  int hot = 0;
  for (int k = 1; k < 48; k++)
    if (nodes[step.surface() + k] > nodes[step.surface() + hot]) hot = k;
  EXPECT_EQ(hot, contact_cell_of(step.geometry(), q, c.u));

  // a pair of equal spheres, each uniform
  std::vector<double> n2(step.nodes(), 310.0), s2(10, 310.0), row2(flow_columns(1), 0.0);
  double q2[4] = {1.0, 0.0, 0.0, 0.0};
  const BedParticle p2 = {1, r, mass, s2.data(), n2.data(), q2, row2.data()};
  const ContactConductance hp = m.pair_contact(1, 1, r, r, 0.05);
  const BedPair pair = {0, 1, true, hp, {0.3, 0.2, 0.9}};
  step.begin(2, 2, 1e-6);
  step.pair_flow(pair, p, p2);
  double mean_i = 0.0;
  std::vector<double> wi(48);
  step.shares(q, pair.u, hp, r, 1.0, wi.data());
  for (int k = 0; k < 48; k++) mean_i += wi[k] * nodes[step.surface() + k];
  // to the round-off of the shares' sum (1 within 1e-14) times H 310 K
  EXPECT_NEAR(step.flows.gas[0], hp.gas * (310.0 - mean_i), hp.gas * 310.0 * 1e-14);
  EXPECT_NEAR(step.flows.gas[1], -step.flows.gas[0], 1e-18);
  EXPECT_NEAR(step.flows.solid[0], -step.flows.solid[1], 1e-18);
}

// A near contact's footprint (the lens of hearth_heat_kernels.h over the
// cells, LensGap): exact shares and the near/far split against brute force,
// flat wall and equal spheres, two gaps, cutoff 0.4 r.  The brute force at
// 2000 x 3000 samples differs from the shares by up to 5.9e-5, at 4000 x
// 12000 by 1.0e-5: its own error; the bound is the coarse one's.
TEST(Footprint, NearContactLensAgainstBruteForce) {
  std::mt19937 rng(23);
  double worst_exact = 0.0, worst_fast = 0.0;
  for (int n : {12, 48, 192}) {
    const SphereCells cells(n);
    Footprint fp(cells);
    std::vector<double> w(n), fast(n);
    for (int trial = 0; trial < 4; trial++) {
      double u[3];
      random_direction(rng, u);
      const double kappa = trial % 2 ? 1.0 : 0.0, q = 1.0 + kappa;
      const double g_in = trial < 2 ? 1.7e-3 : 0.05, g_out = 0.4 + 1.7e-3;
      const LensGap gap = {g_in, g_out};
      fp.exact_weights(u, 0.0, kappa, w.data(), gap);
      fp.weights(u, 0.0, kappa, fast.data(), gap);
      const std::vector<double> ref = brute_force_lens(cells, u, q, g_in, g_out, 2000, 3000);
      double sum = 0.0;
      for (int c = 0; c < n; c++) {
        EXPECT_NEAR(w[c], ref[c], 1e-4) << n << " cells, cell " << c;
        EXPECT_NEAR(fast[c], ref[c], 1e-3) << n << " cells, cell " << c;
        worst_exact = std::fmax(worst_exact, std::fabs(w[c] - ref[c]));
        worst_fast = std::fmax(worst_fast, std::fabs(fast[c] - ref[c]));
        sum += fast[c];
      }
      EXPECT_NEAR(sum, 1.0, 1e-12);
    }
  }
  std::printf("near contact: largest difference against brute force, exact %.2e, near/far %.2e\n",
              worst_exact, worst_fast);
}

// The memoised touching footprint (touching_weights): the shares of the
// snapped direction, rescaled to the contact's own a_c (and, where the contact
// circle crosses a cell edge, less the segment beyond it), against the exact
// shares there (the near/far split's bound), and against the exact shares
// of the true direction (the snapping's own error, measured); sums 1; the
// same values from a fresh footprint (a pure function: ranks and replays
// agree).  Contacts up to sin theta_c = 0.1, so that many circles cross an edge.
TEST(Footprint, MemoisedTouchingSharesAgainstExact) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double kappas[] = {0.0, 1.0, -0.0364};
  for (int n : {12, 48, 192}) {
    const SphereCells cells(n);
    Footprint fp(cells), fresh(cells);
    std::vector<double> memo(n), again(n), exact(n), snapped(n);
    double worst_snap = 0.0, worst_true = 0.0;
    for (int trial = 0; trial < 600; trial++) {
      double u[3];
      random_direction(rng, u);
      const double sin_c = std::pow(10.0, -3.5 + 2.5 * unit(rng)), kappa = kappas[trial % 3];
      fp.touching_weights(u, sin_c, kappa, memo.data());
      fp.touching_weights(u, sin_c * 1.3, kappa, again.data());  // a memo hit, another a_c
      fp.touching_weights(u, sin_c, kappa, again.data());
      double sum = 0.0;
      for (int c = 0; c < n; c++) {
        sum += memo[c];
        EXPECT_EQ(memo[c], again[c]);
        EXPECT_GT(memo[c], -1e-9);
      }
      EXPECT_NEAR(sum, 1.0, 1e-12);
      // the bin's centre: the direction the footprint is integrated for
      double centre[3];
      const int N = Footprint::kSnapBins;
      const double ax = std::fabs(u[0]), ay = std::fabs(u[1]), az = std::fabs(u[2]);
      const int axis = ax >= ay && ax >= az ? 0 : ay >= az ? 1 : 2;
      const int p = (axis + 1) % 3, q = (axis + 2) % 3;
      const double m = std::fabs(u[axis]);
      centre[axis] = u[axis] < 0 ? -1.0 : 1.0;
      centre[p] = -1.0 + (std::floor((u[p] / m + 1.0) * 0.5 * N) + 0.5) * 2.0 / N;
      centre[q] = -1.0 + (std::floor((u[q] / m + 1.0) * 0.5 * N) + 0.5) * 2.0 / N;
      const double len =
          std::sqrt(centre[0] * centre[0] + centre[1] * centre[1] + centre[2] * centre[2]);
      for (int d = 0; d < 3; d++) centre[d] /= len;
      const double best = u[0] * centre[0] + u[1] * centre[1] + u[2] * centre[2];
      // within half a bin's diagonal (largest at a face's centre)
      EXPECT_LT(std::acos(std::fmin(1.0, best)), std::atan(std::sqrt(2.0) / N) + 1e-12);
      fp.exact_weights(centre, sin_c, kappa, snapped.data());
      fp.exact_weights(u, sin_c, kappa, exact.data());
      for (int c = 0; c < n; c++) {
        worst_snap = std::fmax(worst_snap, std::fabs(memo[c] - snapped[c]));
        worst_true = std::fmax(worst_true, std::fabs(memo[c] - exact[c]));
      }
      fresh.touching_weights(u, sin_c, kappa, again.data());
      for (int c = 0; c < n; c++) EXPECT_EQ(memo[c], again[c]) << n << " " << trial;
    }
    // measured 1.5e-7 / 3.0e-4 / 8.4e-5 (12 cells: weights() is exact_weights)
    EXPECT_LT(worst_snap, 1e-3) << n;
    // measured 0.27 / 0.18 / 0.34: a small contact (sin theta_c down to 3e-4)
    // within 15 mrad of a cell edge moves that much of its concentrated
    // footprint to the next cell
    EXPECT_LT(worst_true, 0.45) << n;
    std::printf("%d cells: memoised shares - exact at the bin's centre %.2e, at the contact %.2e\n",
                n, worst_snap, worst_true);
  }
}

// The segment of a contact circle beyond a cell edge (touching_weights'
// correction where the circle crosses an edge) against a brute-force sum
// over the sphere in (ln theta, phi) about the contact, for a meridian and a
// latitude circle (from inside and outside), three curvatures.
TEST(Footprint, SegmentBeyondAnEdgeAgainstBruteForce) {
  const SphereCells cells(48);
  const Footprint fp(cells);
  const double theta_s = std::asin(1e-6);
  double worst = 0.0;
  for (double kappa : {0.0, 1.0, -0.0364}) {
    const FootprintShape shape(kappa);
    for (int kind = 0; kind < 3; kind++)
      for (double d : {1e-4, 3e-3, 0.03})
        for (double theta_c : {0.02, 0.1}) {
          if (d >= theta_c) continue;
          // the edge and the contact u at distance d from it; e1 towards it
          const double t_k = 0.5857;  // a latitude circle near a cap
          CellEdge e;
          double u[3], e1[3];
          if (kind == 0) {  // the meridian at azimuth 0, u east of it
            e = {false, 0.0, 0.3, 2.8, 0, 1, 0.0, 1.0};
            u[0] = std::cos(d), u[1] = std::sin(d), u[2] = 0.0;
            e1[0] = std::sin(d), e1[1] = -std::cos(d), e1[2] = 0.0;
          } else {  // the latitude circle t_k, u north (kind 1) or south (2) of it
            e = {true, t_k, -1.0, 1.0, 0, 1, std::sin(t_k), std::cos(t_k)};
            const double t_u = kind == 1 ? t_k - d : t_k + d, sg = kind == 1 ? 1.0 : -1.0;
            u[0] = std::sin(t_u), u[1] = 0.0, u[2] = std::cos(t_u);
            e1[0] = sg * std::cos(t_u), e1[1] = 0.0, e1[2] = -sg * std::sin(t_u);
          }
          const double e2[3] = {u[1] * e1[2] - u[2] * e1[1], u[2] * e1[0] - u[0] * e1[2],
                                u[0] * e1[1] - u[1] * e1[0]};
          const int n_t = 2000, n_p = 2000;
          const double l0 = std::log(theta_s), l1 = std::log(theta_c);
          double brute = 0.0;
          for (int i = 0; i < n_t; i++) {
            const double th = std::exp(l0 + (l1 - l0) * (i + 0.5) / n_t);
            const double x = 1.0 - std::cos(th);
            const double w =
                brute_density(x, kappa) * std::sin(th) * th * (l1 - l0) / n_t * 2.0 * kPi / n_p;
            for (int j = 0; j < n_p; j++) {
              const double ph = 2.0 * kPi * (j + 0.5) / n_p;
              double n[3];
              for (int k = 0; k < 3; k++)
                n[k] = std::cos(th) * u[k] +
                       std::sin(th) * (std::cos(ph) * e1[k] + std::sin(ph) * e2[k]);
              const bool beyond = kind == 0   ? n[1] < 0.0
                                  : kind == 1 ? n[2] < e.cos_fixed
                                              : n[2] > e.cos_fixed;
              if (beyond) brute += w;
            }
          }
          const double seg = fp.segment_integral(e, u, d, theta_c, shape);
          const double rel = std::fabs(seg - brute) / brute;
          worst = std::fmax(worst, rel);
          EXPECT_LT(rel, 3e-4) << kappa << " " << kind << " " << d << " " << theta_c;
        }
  }
  std::printf("segment beyond an edge: largest relative difference against brute force %.2e\n",
              worst);
}

// More bins than the memo holds: the oldest make room, the values stay those
// of a fresh footprint.
TEST(Footprint, MemoOverflowKeepsTheValues) {
  const SphereCells cells(48);
  Footprint fp(cells, 1000 * 48 * sizeof(float));  // shares of 1,000 bins: fewer fit
  std::mt19937 rng(37);
  std::vector<double> w(48), ref(48);
  double first[3];
  random_direction(rng, first);
  fp.touching_weights(first, 6e-3, 0.0, ref.data());
  for (int k = 0; k < 5000; k++) {
    double u[3];
    random_direction(rng, u);
    fp.touching_weights(u, 6e-3, 0.0, w.data());
  }
  EXPECT_LT(fp.memo_capacity(), size_t(1000));  // with each bin's bookkeeping
  EXPECT_EQ(fp.memo_size(), fp.memo_capacity());
  fp.touching_weights(first, 6e-3, 0.0, w.data());  // dropped long ago: integrated again
  for (int c = 0; c < 48; c++) EXPECT_EQ(w[c], ref[c]);
}
