// The footprint of a contact's gas layer on an orientation-resolved
// particle (hearth_sphere_cells.h): how the gas-layer conductance H_g of
// eqs. 9-11 is shared among the surface cells.  No LIGGGHTS types.
//
// Physics.  The gas layer spans the side of the particle facing the contact
// (A_g ~ 2 pi r^2, eq. 10).  Heat crosses it along the contact axis, in flux
// tubes parallel to it (the picture behind eqs. 9-11): at the distance rho
// from the axis the gap between the two surfaces, measured along the axis, is
//   h(rho) = r_i (1 - cos theta) + (1 - sqrt(1 - kappa^2 sin^2 theta)) / kappa * r_i,
// theta the angle on particle i from the contact point (rho = r_i sin theta),
// kappa = r_i / R_j the signed curvature ratio of the partner (a particle of
// radius R_j = r_j; a wall of signed radius R_w, > 0 convex, < 0 concave as
// in eq. 7; 0 flat).  Flat wall: h = r (1 - cos theta); two equal spheres:
// twice that.  A tube carries lambda_g / h per projected area dA cos theta, so
// per unit surface of particle i the density is
//   f(theta) ~ cos theta / h(theta),   theta_c < theta < theta_max,
// cut off inside the contact circle, sin theta_c = a_c / r_i (eq. 5; the solid
// contact H_c of eq. 4 enters the cell under the contact), and outside where
// no surface faces it: theta_max = pi/2, or asin(1/kappa) when the partner is
// smaller (kappa > 1).  The distribution is normalised: the cells' shares sum
// to 1 and the contact's H_g stays eqs. 9-11's.  With x = 1 - cos theta, the
// share of the band x1 < x < x2 is Phi(x2) - Phi(x1) over Phi(x_max),
//   Phi(x) = ln(x / x_c) - (x - x_c)        (flat wall, equal spheres: q const)
// and in general (1/q0)(ln(x/x_c) - (x - x_c)) + Psi(x) - Psi(x_c), with
// q = h / (r_i x) = 1 + kappa (2 - x) / (1 + sqrt(1 - kappa^2 x (2 - x))),
// q0 = 1 + kappa = 2 r_i / r_eff, and Psi the smooth remainder, tabulated
// once per kappa (cubic Hermite with its exact derivative).
//
// A cell's share, exactly.  Phi is axisymmetric about the contact direction
// u: f = Laplacian of F on the unit sphere with sin theta F' = Phi.  By the
// divergence theorem a cell's share is the flux of grad F out of its edges,
//   w_c = (1 / 2 pi Phi_max) sum over edges of  int -(nu . u) Phi(x) / (x (2 - x)) ds,
// nu the edge's outward normal (plus 2 pi Phi_max for the cell holding -u).
// The edges are arcs of latitude circles and meridians of the body frame:
// Gauss-Legendre (8 points) on pieces split at the points nearest u and -u and
// where an edge crosses the contact circle, graded geometrically (ratio 3)
// from the end nearest u or -u.  Each edge is integrated once and enters its
// two cells with opposite signs, so the shares telescope; they are divided by
// their computed sum (1 to round-off).  Cells entirely beyond theta_max get
// nothing and their shared edges are skipped.  Accuracy against brute-force
// integration: tests/liggghts_plugin/test_footprint.cpp.  This is
// Footprint::exact_weights.
//
// A near contact (surfaces a gap s apart, hearth_heat_kernels.h
// near_conductance) spreads its lens the same way, without a contact circle:
// the tube at x carries lambda_g (1 / (h + s + l) - 1 / (h + s_c + l)), per dx
// (1 - x) (1 / (q x + g_in) - 1 / (q x + g_out)), g = (s + l) / r_i and
// (s_c + l) / r_i (LensGap), whose Phi is closed with q taken as q0 (exact on
// a flat wall and between equal spheres; elsewhere q varies by at most
// kappa / 2 over the hemisphere).  Tests: brute force in test_footprint.cpp.
//
// The near/far split (Footprint::weights, the one the updates use, from 24
// cells; fewer take exact_weights).  Only the cells near the contact need the
// edge integrals: those coming within max(3 theta_c, 0.15 s) of u (s =
// sqrt(4 pi / n_c), the cell size; so also every cell the contact circle
// crosses) and, for kappa > 1, those straddling theta_max, where the density
// jumps.  Their edges are integrated as above with the 4-point rule (each
// edge once per call) and their shares are exact to ~1e-5.  Every other cell
// of the facing hemisphere is integrated by a Gauss rule in (cos theta, phi)
// precomputed per cell in the body frame: 8 x 8 points within 0.75 s of u,
// 4 x 4 beyond (a cap: 8 or 16 equally spaced azimuths), the density
// (1 - x) / (x q) at each point (a dot product and q, no transcendental for
// kappa 0 or 1); cells entirely beyond theta_max are skipped by their
// precomputed angular radius.  The far cells then take what the near ones
// leave of the whole, in proportion to their rules, so the shares sum to 1
// and the contact's H_g stays eqs. 9-11's.  Against exact_weights (43,000
// random directions, sin theta_c 1e-4 to 0.3, six kappas): at most 5.2e-4 of
// a share at 48 cells, 5.0e-4 at 192 (the test's bound: 1e-3); about 6 (48)
// and 9 (192) times faster per call.
#ifndef HEARTH_FOOTPRINT_H
#define HEARTH_FOOTPRINT_H

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "hearth_heat_kernels.h"
#include "hearth_sphere_cells.h"

namespace hearth {

// Gauss-Legendre rule of n points on [-1, 1] (n = 2, 3, 4 or 8): nodes x,
// weights w.  The footprint's one table of them.
struct GaussRule {
  int n;
  const double *x, *w;
};
inline GaussRule gauss_legendre(int n) {
  static const double x2[2] = {-0.5773502691896258, 0.5773502691896258};
  static const double w2[2] = {1.0, 1.0};
  static const double x3[3] = {-0.7745966692414834, 0.0, 0.7745966692414834};
  static const double w3[3] = {0.5555555555555556, 0.8888888888888888, 0.5555555555555556};
  static const double x4[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                               0.8611363115940526};
  static const double w4[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                               0.3478548451374538};
  static const double x8[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                               -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                               0.7966664774136267,  0.9602898564975363};
  static const double w8[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                               0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                               0.2223810344533745, 0.1012285362903763};
  switch (n) {
    case 2:
      return {2, x2, w2};
    case 3:
      return {3, x3, w3};
    case 8:
      return {8, x8, w8};
    default:
      return {4, x4, w4};
  }
}

// A near contact's lens offsets over the particle radius: the tube of the
// local gap h carries lambda_g (1 / (h + s + l) - 1 / (h + s_c + l))
// (hearth_heat_kernels.h, near_conductance): inner = (s + l) / r_i,
// outer = (s_c + l) / r_i; both 0 for a touching contact.
struct LensGap {
  double inner, outer;
  bool near() const { return inner > 0.0; }
};

// The radial profile of the gas layer's footprint for a curvature ratio
// kappa and a cutoff x_c = 1 - cos theta_c: Phi(x), the share (unnormalised)
// within x of the contact.
class FootprintShape {
 public:
  explicit FootprintShape(double kappa) : kappa_(kappa) {
    x_max_ = kappa > 1.0 ? 1.0 - std::sqrt(1.0 - 1.0 / (kappa * kappa)) : 1.0;
    q0_ = 1.0 + kappa;
    exact_ = kappa == 0.0 || kappa == 1.0;  // q constant: Psi = 0
    if (!exact_) tabulate();
  }
  double kappa() const { return kappa_; }
  double x_max() const { return x_max_; }
  double q0() const { return q0_; }
  // q(x) = h / (r_i x)
  double q(double x) const {
    if (exact_) return q0_;  // kappa 0 or 1: q constant
    const double s2 = x * (2.0 - x);
    return 1.0 + kappa_ * (2.0 - x) / (1.0 + std::sqrt(std::max(0.0, 1.0 - kappa_ * kappa_ * s2)));
  }
  // the density per dx: (1 - x) / (x q); a near contact's lens (gap.near()):
  // (1 - x) (1 / (q x + g_in) - 1 / (q x + g_out)), q taken as q0
  double density(double x, const LensGap &gap) const {
    if (gap.near()) return (1.0 - x) * (1.0 / (q0_ * x + gap.inner) - 1.0 / (q0_ * x + gap.outer));
    return (1.0 - x) / (x * q(x));
  }
  // Phi(x) for the cutoff x_c (0 inside, constant beyond x_max); a near
  // contact's (x_c 0): (1/q0) [(1 + A_in) ln(1 + x/A_in) - (1 + A_out) ln(1 + x/A_out)],
  // A = g / q0
  double phi(double x, double x_c, const LensGap &gap) const {
    if (x <= x_c) return 0.0;
    if (x > x_max_) x = x_max_;
    if (gap.near()) {
      const double a = gap.inner / q0_, b = gap.outer / q0_;
      return ((1.0 + a) * std::log1p(x / a) - (1.0 + b) * std::log1p(x / b)) / q0_;
    }
    double v = (std::log(x / x_c) - (x - x_c)) / q0_;
    if (!exact_) v += psi(x) - psi(x_c);
    return v;
  }

 private:
  static const int kTable = 4096;
  double kappa_, x_max_, q0_;
  bool exact_;
  std::vector<double> psi_, dpsi_;
  // Psi' = (1 - x)/x (1/q - 1/q0), smooth (-> a constant at 0)
  double dpsi(double x) const {
    if (x < 1e-12) x = 1e-12;
    return (1.0 - x) / x * (1.0 / q(x) - 1.0 / q0_);
  }
  void tabulate() {
    psi_.assign(kTable + 1, 0.0);
    dpsi_.assign(kTable + 1, 0.0);
    const double h = x_max_ / kTable;
    const GaussRule r = gauss_legendre(4);
    for (int k = 0; k <= kTable; k++) dpsi_[k] = dpsi(k * h);
    for (int k = 0; k < kTable; k++) {
      double s = 0.0;
      for (int g = 0; g < r.n; g++) s += r.w[g] * dpsi((k + 0.5 + 0.5 * r.x[g]) * h);
      psi_[k + 1] = psi_[k] + 0.5 * h * s;
    }
  }
  double psi(double x) const {  // cubic Hermite with the exact derivative
    const double h = x_max_ / kTable;
    const double t = std::min(std::max(x / h, 0.0), static_cast<double>(kTable));
    int k = static_cast<int>(t);
    if (k >= kTable) k = kTable - 1;
    const double s = t - k, s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * psi_[k] + (s3 - 2 * s2 + s) * h * dpsi_[k] +
           (-2 * s3 + 3 * s2) * psi_[k + 1] + (s3 - s2) * h * dpsi_[k + 1];
  }
};

// The edges of a cell set, each once: an arc of the latitude circle theta
// (phi from t0 to t1) between cell a (north, smaller theta) and b, or a
// meridian phi (theta from t0 to t1) between a (west) and b (east).
struct CellEdge {
  bool latitude;
  double fixed, t0, t1;
  int a, b;
  double sin_fixed, cos_fixed;
};

inline std::vector<CellEdge> cell_edges(const SphereCells &cells) {
  std::vector<CellEdge> edges;
  const std::vector<double> &lim = cells.zone_limits();
  const std::vector<int> &m = cells.zone_cells(), &first = cells.zone_first();
  const std::vector<double> &off = cells.zone_offsets();
  const int zones = static_cast<int>(m.size());
  const double two_pi = 2.0 * kPi;
  for (int z = 0; z < zones; z++) {
    if (m[z] > 1) {
      const double w = two_pi / m[z];
      for (int s = 0; s < m[z]; s++) {
        const double p = off[z] + s * w;
        const CellEdge e = {
            false,        p,           lim[z],     lim[z + 1], first[z] + (s + m[z] - 1) % m[z],
            first[z] + s, std::sin(p), std::cos(p)};
        edges.push_back(e);
      }
    }
    if (z + 1 == zones) continue;
    // the circle between zones z and z+1: the pieces between both zones' sector boundaries
    std::vector<double> cut;
    for (int y = z; y <= z + 1; y++)
      if (m[y] > 1)
        for (int s = 0; s < m[y]; s++) {
          double p = off[y] + s * two_pi / m[y];
          p -= two_pi * std::floor(p / two_pi);
          cut.push_back(p);
        }
    std::sort(cut.begin(), cut.end());
    if (cut.empty()) cut.push_back(0.0);
    const size_t n = cut.size();
    for (size_t k = 0; k < n; k++) {
      const double p0 = cut[k], p1 = k + 1 < n ? cut[k + 1] : cut[0] + two_pi;
      if (p1 - p0 < 1e-12) continue;
      const double mid = 0.5 * (p0 + p1), theta = lim[z + 1];
      const double north = 0.5 * (lim[z] + theta), south = 0.5 * (theta + lim[z + 2]);
      const int a = cells.cell_of(std::sin(north) * std::cos(mid), std::sin(north) * std::sin(mid),
                                  std::cos(north));
      const int b = cells.cell_of(std::sin(south) * std::cos(mid), std::sin(south) * std::sin(mid),
                                  std::cos(south));
      const CellEdge e = {true, theta, p0, p1, a, b, std::sin(theta), std::cos(theta)};
      edges.push_back(e);
    }
  }
  return edges;
}

// The footprint of a cell set: each contact's gas-layer shares of the cells.
class Footprint {
 public:
  // memo_bytes: the most touching_weights keeps of memoised shares
  explicit Footprint(const SphereCells &cells, size_t memo_bytes = kMemoBytes)
      : cells_(&cells), edges_(cell_edges(cells)), n_c_(cells.size()), memo_bytes_(memo_bytes) {
    prepare_cells();
  }
  int cells() const { return n_c_; }
  const std::vector<CellEdge> &edges() const { return edges_; }

  // The shares w[0..n_c) (sum 1) of a contact in the body-frame unit
  // direction u, contact radius a_c over the particle radius (sin theta_c),
  // partner curvature ratio kappa (r_i / R_j, 0 flat); the near/far split
  // (the cells near the contact exact, the rest by per-cell quadrature).
  void weights(const double *u, double sin_theta_c, double kappa, double *w,
               const LensGap &gap = LensGap()) {
    if (n_c_ < kFastCells) {
      exact_weights(u, sin_theta_c, kappa, w, gap);
      return;
    }
    const FootprintShape &shape = this->shape(kappa);
    const double sc = std::min(std::max(sin_theta_c, 1e-6), 1.0);
    const double x_c = one_minus_cos(sc);
    const double x_c_used = std::min(x_c, 0.5 * shape.x_max());
    const double x_max = shape.x_max();
    const double theta_c = std::acos(1.0 - x_c_used), theta_max = std::acos(1.0 - x_max);
    // near: the cell comes within theta_near of u (then it also holds or
    // crosses the contact circle), or straddles the layer's outer edge where
    // the density jumps there (kappa > 1)
    const double theta_near = std::max(near_contact() * theta_c, near_cells() * scale_);
    const double cn = std::cos(theta_near), sn = std::sin(theta_near);
    const double theta_mid = std::max(theta_near, mid_cells() * scale_);
    const double cd = std::cos(theta_mid), sd = std::sin(theta_mid);
    const double cm = std::cos(theta_max), sm = std::sin(theta_max);
    const bool jump = x_max < 1.0;
    const double total = 2.0 * kPi * shape.phi(x_max, x_c_used, gap);
    ++stamp_;
    if (stamp_ == 0) {
      std::fill(edge_stamp_.begin(), edge_stamp_.end(), 0u);
      stamp_ = 1;
    }
    double near_sum = 0.0, far_sum = 0.0;
    const int anti = cells_->cell_of(-u[0], -u[1], -u[2]);
    far_.clear();
    for (int c = 0; c < n_c_; c++) {
      const double *m = cells_->centre(c);
      const double d = u[0] * m[0] + u[1] * m[1] + u[2] * m[2];  // cos of the centre's angle
      const double cr = cos_radius_[c], sr = sin_radius_[c];
      // beyond theta_max: angle - radius > theta_max
      if (theta_max + radius_[c] < kPi && d < cm * cr - sm * sr) {
        w[c] = 0.0;
        continue;
      }
      bool near = theta_near + radius_[c] >= kPi || d >= cn * cr - sn * sr;
      if (!near && jump) {
        // straddles theta_max: angle + radius > theta_max as well
        near = theta_max - radius_[c] <= 0.0 || d <= cm * cr + sm * sr;
      }
      if (near) {
        double s = 0.0;
        const int *e = &cell_edge_[cell_edge_first_[c]];
        const int ne = cell_edge_first_[c + 1] - cell_edge_first_[c];
        for (int k = 0; k < ne; k++) {
          const int idx = e[k] >> 1;
          if (edge_stamp_[idx] != stamp_) {
            edge_stamp_[idx] = stamp_;
            edge_value_[idx] = edge_flux(edges_[idx], u, shape, x_c_used, gap, 3.0, false);
          }
          s += (e[k] & 1) ? -edge_value_[idx] : edge_value_[idx];
        }
        if (c == anti) s += total;
        w[c] = std::max(s / total, 0.0);  // a share >= 0 (round-off of the 4-point rule)
        near_sum += w[c];
      } else {
        // within theta_mid: the fine rule
        const bool mid = theta_mid + radius_[c] >= kPi || d >= cd * cr - sd * sr;
        const Rule &r = mid ? fine_ : coarse_;
        const double *p = &r.point[3 * r.first[c]];
        const double *a = &r.weight[r.first[c]];
        const int np = r.first[c + 1] - r.first[c];
        double s = 0.0;
        for (int k = 0; k < np; k++, p += 3) {
          const double x = 1.0 - (u[0] * p[0] + u[1] * p[1] + u[2] * p[2]);
          if (x <= x_c_used || x >= x_max) continue;
          s += a[k] * shape.density(x, gap);
        }
        w[c] = s;
        far_sum += s;
        far_.push_back(c);
      }
    }
    // the far cells take what the near ones leave (the exact total), in
    // proportion to their quadratures
    const double rest = 1.0 - near_sum;
    if (!far_.empty() && far_sum > 0.0) {
      const double f = rest / far_sum;
      for (size_t k = 0; k < far_.size(); k++) w[far_[k]] *= f;
    } else if (!far_.empty() && std::fabs(rest) > 1e-9) {
      exact_weights(u, sin_theta_c, kappa, w, gap);
      return;
    }
    double sum = 0.0;
    for (int c = 0; c < n_c_; c++) sum += w[c];
    for (int c = 0; c < n_c_; c++) w[c] /= sum;
  }

  // The shares of a touching contact as the updates use them: weights() for
  // the direction u snapped to the centre of its bin of a cube-map grid
  // (kSnapBins per face edge, odd so that the faces' centres, a resting
  // contact's poles, are bins' centres: bins of at most 2 / kSnapBins =
  // 21 mrad, so the footprint sits within 15 mrad of the contact, 0.15 mm on
  // a 20 mm sphere, less than a resting POM sphere's contact radius a_c),
  // memoised.  Outside the contact circle the density does not depend on
  // a_c; a_c moves the total 2 pi Phi(x_max) and what the cell holding the
  // circle keeps.  So each (kappa, bin) is integrated once (at a vanishing
  // a_c), kept in a table of every bin (single precision, at most memo_bytes,
  // the oldest bin dropped first), and every later contact in the bin takes
  // those shares rescaled to its own total, the circle's cell the rest.  A
  // circle across one of that cell's edges (no vertex inside it) takes from
  // the cell beyond the part of the vanishing a_c's footprint that now lies
  // inside the circle there (segment_integral, exact); a circle holding a
  // vertex, or wider than a quarter of a cell, takes weights() of the snapped
  // direction in full.  A pure function of its arguments: the same shares on
  // every rank, in the replay and after a restart.
  void touching_weights(const double *u, double sin_theta_c, double kappa, double *w) {
    if (n_c_ == 1) {
      w[0] = 1.0;
      return;
    }
    const size_t kind = shape_index(kappa);
    double snapped[3];
    const size_t bin = snap(u, snapped);
    // the slot first, so that the row and its bookkeeping are fetched together
    const size_t slot = memo(kind, bin, snapped, kappa);
    const float *d = &memo_shares_[slot * static_cast<size_t>(n_c_)];
    const Memo &m = memo_[slot];
    // the row is far in memory: fetch it while the contact's own numbers are made
    for (int c = 0; c < n_c_; c += 16) __builtin_prefetch(d + c);
    const FootprintShape &shape = shapes_[kind];
    const double sc = std::min(std::max(sin_theta_c, 1e-6), 1.0);
    const double theta_c = std::asin(sc);
    const double x_c = one_minus_cos(sc);
    if (!(theta_c < m.reach) || x_c >= 0.5 * shape.x_max()) {
      weights(snapped, sin_theta_c, kappa, w);
      return;
    }
    const double phi_c = shape.phi(shape.x_max(), x_c, LensGap());
    const double f = m.total / phi_c;
    double sum = 0.0;  // of every share (all >= 0)
    for (int c = 0; c < n_c_; c++) {
      w[c] = d[c] * f;
      sum += w[c];
    }
    for (int k = 0; k < m.edges && m.distance[k] < theta_c; k++) {
      double &beyond = w[m.beyond[k]];
      const double before = beyond;
      beyond = std::max(
          before - segment_integral(edges_[m.edge[k]], snapped, m.distance[k], theta_c, shape) /
                       (2.0 * kPi * phi_c),
          0.0);
      sum += beyond - before;
    }
    w[m.cell] = 1.0 - (sum - w[m.cell]);  // the circle's cell: the rest
  }
  // memoised bins, and the most the budget holds (for tests)
  size_t memo_size() const { return memo_filled_; }
  size_t memo_capacity() const {
    // per slot its shares, its Memo and its owner
    const size_t per_slot =
        sizeof(float) * static_cast<size_t>(n_c_) + sizeof(Memo) + sizeof(size_t);
    return std::max<size_t>(1, memo_bytes_ / per_slot);
  }

  // The part of a touching footprint's integral I = int (1 - x) / (x q) dOmega
  // (sr) about the direction u that lies between the circles theta_s < theta_c
  // and beyond the edge e, d from u (the circle holds no vertex of e).  The
  // circle of radius theta about u crosses e's circle n . a = b (a great
  // circle for a meridian, a latitude circle) at the polar angles +-phi_e,
  //   cos phi_e = (b - A cos theta) / (B sin theta),  A = u . a,  B = -+sqrt(1 - A^2),
  // so I = int 2 phi_e(theta) dPhi, from theta = max(d, theta_s) to theta_c:
  // in ln theta the density dPhi / d ln theta = (1 - x) / (x q) sin theta
  // theta is smooth (-> 2 / q0), and with ln theta = ln max(d, theta_s) + T s^2
  // phi_e's square root at theta = d is too: Gauss-Legendre on two halves of s.
  double segment_integral(const CellEdge &e, const double *u, double d, double theta_c,
                          const FootprintShape &shape) const {
    const double theta_s = std::asin(kSmallSin);
    const double d0 = std::max(d, theta_s);
    if (d0 >= theta_c) return 0.0;
    double a[3], b;
    if (e.latitude) {
      a[0] = a[1] = 0.0;
      a[2] = 1.0;
      b = e.cos_fixed;
    } else {
      a[0] = -e.sin_fixed;
      a[1] = e.cos_fixed;
      a[2] = 0.0;
      b = 0.0;
    }
    const double A = dot(u, a);
    const double B = (A > b ? -1.0 : 1.0) * std::sqrt(std::max(0.0, 1.0 - A * A));
    const double T = std::log(theta_c / d0);
    const GaussRule r = gauss_legendre(8);
    double sum = 0.0;
    for (int half = 0; half < 2; half++)
      for (int k = 0; k < r.n; k++) {
        const double sv = 0.25 * (1.0 + r.x[k]) + 0.5 * half;
        const double theta = d0 * std::exp(T * sv * sv);
        const double st = std::sin(theta), h = std::sin(0.5 * theta), x = 2.0 * h * h;
        const double c = B != 0.0 ? (b - A * std::cos(theta)) / (B * st) : 1.0;
        const double phi_e = std::acos(std::min(1.0, std::max(-1.0, c)));
        const double density = shape.density(x, LensGap()) * st * theta;
        sum += 0.25 * r.w[k] * 2.0 * phi_e * density * 2.0 * T * sv;
      }
    return sum;
  }

  // The shares by edge integration over every cell of the facing hemisphere
  // (the reference of weights(), and its near cells).
  void exact_weights(const double *u, double sin_theta_c, double kappa, double *w,
                     const LensGap &gap = LensGap()) {
    if (n_c_ == 1) {
      w[0] = 1.0;
      return;
    }
    const FootprintShape &shape = this->shape(kappa);
    const double sc = std::min(std::max(sin_theta_c, 1e-6), 1.0);
    const double x_c = one_minus_cos(sc);
    const double x_c_used = std::min(x_c, 0.5 * shape.x_max());
    const double cos_max = 1.0 - shape.x_max();
    // cells beyond theta_max: nothing (their min distance from u over their edges)
    near_.assign(n_c_, 0);
    near_[cells_->cell_of(u[0], u[1], u[2])] = 1;
    for (size_t k = 0; k < edges_.size(); k++) {
      const CellEdge &e = edges_[k];
      if (near_[e.a] && near_[e.b]) continue;
      if (max_dot(e, u) > cos_max - 1e-12) near_[e.a] = near_[e.b] = 1;
    }
    for (int c = 0; c < n_c_; c++) w[c] = 0.0;
    for (size_t k = 0; k < edges_.size(); k++) {
      const CellEdge &e = edges_[k];
      if (!near_[e.a] && !near_[e.b]) continue;
      const double flux = edge_flux(e, u, shape, x_c_used, gap);
      w[e.a] += flux;
      w[e.b] -= flux;
    }
    const int anti = cells_->cell_of(-u[0], -u[1], -u[2]);
    if (near_[anti]) w[anti] += 2.0 * kPi * shape.phi(shape.x_max(), x_c_used, gap);
    double sum = 0.0;
    for (int c = 0; c < n_c_; c++) {
      if (!near_[c]) w[c] = 0.0;
      sum += w[c];
    }
    for (int c = 0; c < n_c_; c++) w[c] /= sum;
  }

  // The shape of kappa, kept (a bed has few kinds of contact).
  const FootprintShape &shape(double kappa) { return shapes_[shape_index(kappa)]; }

  // x = 1 - cos theta from sin theta (theta <= pi/2), without cancellation.
  static double one_minus_cos(double sin_theta) {
    return sin_theta * sin_theta / (1.0 + std::sqrt(std::max(0.0, 1.0 - sin_theta * sin_theta)));
  }

  // The cube-map bins per face edge of touching_weights, and the most bytes
  // of shares it keeps by default (512 MiB; 10.8 MiB per curvature at 48
  // cells, 43 MiB at 192, 173 MiB at 768: a hearth's four curvatures fit up
  // to 192 cells).
  static const int kSnapBins = 97;
  static const size_t kMemoBytes = size_t(512) << 20;

 private:
  const SphereCells *cells_;
  std::vector<CellEdge> edges_;
  int n_c_;
  std::vector<FootprintShape> shapes_;  // at most kShapes; a full table starts again
  static const size_t kShapes = 64;
  size_t shape_index(double kappa) {
    for (size_t k = 0; k < shapes_.size(); k++)
      if (shapes_[k].kappa() == kappa) return k;
    if (shapes_.size() >= kShapes) {
      shapes_.clear();
      clear_memo();  // its keys name shapes by index
    }
    shapes_.push_back(FootprintShape(kappa));
    return shapes_.size() - 1;
  }
  // the vanishing a_c of the memo (sin theta_s)
  static constexpr double kSmallSin = 1e-6;
  // touching_weights' memo: per (shape, bin) the shares at a vanishing a_c,
  // the cell holding the snapped direction, its nearest edges (the angular
  // distance to each, the cell beyond it), the reach of the segment rule
  // (the nearest vertex, the next edge, a quarter of a cell) and the total
  // Phi(x_max) they were normalised by; at most kMemoBytes of shares, the
  // oldest bin dropped first
  static const int kMemoEdges = 4;
  struct Memo {
    int cell, edges;
    int beyond[kMemoEdges], edge[kMemoEdges];
    double distance[kMemoEdges];
    double reach, total;
  };
  std::vector<std::vector<int32_t>> bin_slot_;  // per shape, per bin: its slot or -1
  std::vector<Memo> memo_;                      // per slot
  std::vector<size_t> memo_owner_;              // per slot: shape * bins + bin
  std::vector<double> memo_work_;
  std::vector<float> memo_shares_;  // single precision: the shares to 1e-7, the rest exact
  size_t memo_filled_ = 0, memo_next_ = 0;
  static size_t bins() { return 6 * static_cast<size_t>(kSnapBins) * kSnapBins; }
  size_t memo_bytes_;
  void clear_memo() {
    bin_slot_.clear();
    memo_.clear();
    memo_owner_.clear();
    memo_shares_.clear();
    memo_filled_ = memo_next_ = 0;
  }
  // the bin of u (face, i, j) and its centre direction
  static size_t snap(const double *u, double *centre) {
    const double ax = std::fabs(u[0]), ay = std::fabs(u[1]), az = std::fabs(u[2]);
    const int axis = ax >= ay && ax >= az ? 0 : ay >= az ? 1 : 2;
    const int p = (axis + 1) % 3, q = (axis + 2) % 3;
    const double m = std::fabs(u[axis]);
    const int face = 2 * axis + (u[axis] < 0.0 ? 1 : 0);
    const int n = kSnapBins;
    int i = static_cast<int>(std::floor((u[p] / m + 1.0) * 0.5 * n));
    int j = static_cast<int>(std::floor((u[q] / m + 1.0) * 0.5 * n));
    i = std::min(std::max(i, 0), n - 1);
    j = std::min(std::max(j, 0), n - 1);
    double c[3];
    c[axis] = u[axis] < 0.0 ? -1.0 : 1.0;
    c[p] = -1.0 + (i + 0.5) * 2.0 / n;
    c[q] = -1.0 + (j + 0.5) * 2.0 / n;
    const double len = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    for (int d = 0; d < 3; d++) centre[d] = c[d] / len;
    return (static_cast<size_t>(face) * n + i) * n + j;
  }
  // the memo slot of (kind, bin), made if new
  size_t memo(size_t kind, size_t bin, const double *snapped, double kappa) {
    if (bin_slot_.size() <= kind) bin_slot_.resize(kind + 1);
    std::vector<int32_t> &slots = bin_slot_[kind];
    if (slots.empty()) slots.assign(bins(), -1);
    if (slots[bin] >= 0) return static_cast<size_t>(slots[bin]);
    const size_t nc = static_cast<size_t>(n_c_);
    size_t slot;
    if (memo_filled_ < memo_capacity()) {
      slot = memo_filled_++;
      memo_.resize(memo_filled_);
      memo_owner_.resize(memo_filled_);
      memo_shares_.resize(memo_filled_ * nc);
    } else {  // the oldest bin makes room
      slot = memo_next_;
      memo_next_ = (memo_next_ + 1) % memo_filled_;
      bin_slot_[memo_owner_[slot] / bins()][memo_owner_[slot] % bins()] = -1;
    }
    memo_owner_[slot] = kind * bins() + bin;
    slots[bin] = static_cast<int32_t>(slot);
    Memo &m = memo_[slot];
    m.cell = cells_->cell_of(snapped[0], snapped[1], snapped[2]);
    // the snapped direction's nearest edges of its cell, and the reach of the
    // segment rule: no vertex, no further edge and no more than a quarter of
    // a cell within it
    struct Near {
      double distance;
      int beyond, edge;
    };
    std::vector<Near> near;
    double vertex = kPi;
    for (int k = cell_edge_first_[m.cell]; k < cell_edge_first_[m.cell + 1]; k++) {
      const CellEdge &e = edges_[cell_edge_[k] >> 1];
      const double d = std::acos(std::min(1.0, max_dot(e, snapped)));
      near.push_back({d, (cell_edge_[k] & 1) ? e.a : e.b, cell_edge_[k] >> 1});
      double n0[3], n1[3], nu[3];
      point(e, e.t0, n0, nu);
      point(e, e.t1, n1, nu);
      vertex =
          std::min(vertex, std::acos(std::min(1.0, std::max(dot(n0, snapped), dot(n1, snapped)))));
    }
    std::sort(near.begin(), near.end(),
              [](const Near &a, const Near &b) { return a.distance < b.distance; });
    m.edges = std::min(static_cast<int>(near.size()), kMemoEdges);
    for (int k = 0; k < m.edges; k++) {
      m.distance[k] = near[k].distance;
      m.beyond[k] = near[k].beyond;
      m.edge[k] = near[k].edge;
    }
    m.reach = std::min(vertex, 0.25 * scale_);
    if (static_cast<int>(near.size()) > kMemoEdges)
      m.reach = std::min(m.reach, near[kMemoEdges].distance);
    memo_work_.resize(nc);
    weights(snapped, kSmallSin, kappa, memo_work_.data());
    for (size_t c = 0; c < nc; c++) memo_shares_[slot * nc + c] = static_cast<float>(memo_work_[c]);
    const FootprintShape &shape = this->shape(kappa);
    m.total = shape.phi(shape.x_max(), one_minus_cos(kSmallSin), LensGap());
    return slot;
  }
  std::vector<char> near_;
  // the near/far split: below kFastCells cells all exact; near within
  // max(near_contact() theta_c, near_cells() sqrt(4 pi / n_c)) of the contact
  static const int kFastCells = 24;
  static double near_contact() { return 3.0; }  // theta_c
  static double near_cells() { return 0.15; }   // sqrt(4 pi / n_c)
  static double mid_cells() { return 0.75; }    // sqrt(4 pi / n_c)
  static const int kQuad = 4;                   // Gauss points per direction in a far cell
  double scale_ = 0.0;                          // sqrt(4 pi / n_c) [rad]
  std::vector<double> radius_, cos_radius_, sin_radius_;  // angular radius about the centre
  std::vector<int> cell_edge_first_, cell_edge_;          // per cell: 2 edge + (1 where it is b)
  std::vector<unsigned> edge_stamp_;
  std::vector<double> edge_value_;
  unsigned stamp_ = 0;
  // a per-cell quadrature: points (body frame) and weights [sr], cell c's from first[c]
  struct Rule {
    std::vector<int> first;
    std::vector<double> point, weight;
  };
  Rule coarse_, fine_;  // kQuad and 8 Gauss points per direction
  std::vector<int> far_;

  // n Gauss points in cos theta from z0 to z1, n in phi over a sector from p0
  // of width wd (2 n equally spaced for a cap), appended as the next cell's
  static void add_rule(Rule &r, int n, const double *gx, const double *gw, double z0, double z1,
                       bool sector, double p0, double wd) {
    const int nph = sector ? n : 2 * n;
    for (int i = 0; i < n; i++) {
      const double zz = 0.5 * (z0 + z1) + 0.5 * (z1 - z0) * gx[i];
      const double st = std::sqrt(std::max(0.0, 1.0 - zz * zz));
      for (int j = 0; j < nph; j++) {
        double ph, wp;
        if (sector) {
          ph = p0 + 0.5 * wd + 0.5 * wd * gx[j];
          wp = 0.5 * wd * gw[j];
        } else {
          ph = wd * (j + 0.5) / nph;
          wp = wd / nph;
        }
        r.point.push_back(st * std::cos(ph));
        r.point.push_back(st * std::sin(ph));
        r.point.push_back(zz);
        r.weight.push_back(0.5 * (z1 - z0) * gw[i] * wp);
      }
    }
    r.first.push_back(static_cast<int>(r.weight.size()));
  }

  void prepare_cells() {
    scale_ = std::sqrt(4.0 * kPi / n_c_);
    // edges per cell
    std::vector<std::vector<int>> per(n_c_);
    for (size_t k = 0; k < edges_.size(); k++) {
      per[edges_[k].a].push_back(2 * static_cast<int>(k));
      per[edges_[k].b].push_back(2 * static_cast<int>(k) + 1);
    }
    cell_edge_first_.assign(1, 0);
    for (int c = 0; c < n_c_; c++) {
      cell_edge_.insert(cell_edge_.end(), per[c].begin(), per[c].end());
      cell_edge_first_.push_back(static_cast<int>(cell_edge_.size()));
    }
    edge_stamp_.assign(edges_.size(), 0u);
    edge_value_.assign(edges_.size(), 0.0);
    // per cell: its angular radius about the centre (boundary sampled) and
    // a Gauss rule in (cos theta, phi) (area element d cos theta d phi)
    const GaussRule coarse = gauss_legendre(kQuad), fine = gauss_legendre(8);
    const std::vector<double> &lim = cells_->zone_limits();
    const std::vector<int> &m = cells_->zone_cells(), &first = cells_->zone_first();
    const std::vector<double> &off = cells_->zone_offsets();
    radius_.assign(n_c_, 0.0);
    coarse_.first.assign(1, 0);
    fine_.first.assign(1, 0);
    for (size_t z = 0; z < m.size(); z++) {
      const double t0 = lim[z], t1 = lim[z + 1];
      const double z0 = std::cos(t1), z1 = std::cos(t0);
      for (int s = 0; s < m[z]; s++) {
        const int c = first[z] + s;
        const double wd = 2.0 * kPi / m[z];
        const double p0 = m[z] > 1 ? off[z] + s * wd : 0.0, p1 = p0 + wd;
        const double *ce = cells_->centre(c);
        double r = 0.0;
        const int ns = 64;
        for (int i = 0; i <= ns; i++) {
          const double f = static_cast<double>(i) / ns;
          const double th[4] = {t0, t1, t0 + f * (t1 - t0), t0 + f * (t1 - t0)};
          const double ph[4] = {p0 + f * wd, p0 + f * wd, p0, p1};
          for (int j = 0; j < 4; j++) {
            const double n[3] = {std::sin(th[j]) * std::cos(ph[j]),
                                 std::sin(th[j]) * std::sin(ph[j]), std::cos(th[j])};
            r = std::max(r, std::acos(std::max(-1.0, std::min(1.0, dot(n, ce)))));
          }
        }
        radius_[c] = r * (1.0 + 1e-3) + 1e-9;  // the sampled boundary, with a margin
        add_rule(coarse_, coarse.n, coarse.x, coarse.w, z0, z1, m[z] > 1, p0, wd);
        add_rule(fine_, fine.n, fine.x, fine.w, z0, z1, m[z] > 1, p0, wd);
      }
    }
    cos_radius_.resize(n_c_);
    sin_radius_.resize(n_c_);
    for (int c = 0; c < n_c_; c++) {
      cos_radius_[c] = std::cos(radius_[c]);
      sin_radius_[c] = std::sin(radius_[c]);
    }
  }

  // the point of edge e at parameter t, and its normal from a to b
  static void point(const CellEdge &e, double t, double *n, double *nu) {
    if (e.latitude) {
      const double st = e.sin_fixed, ct = e.cos_fixed;
      const double cp = std::cos(t), sp = std::sin(t);
      n[0] = st * cp;
      n[1] = st * sp;
      n[2] = ct;
      nu[0] = ct * cp;
      nu[1] = ct * sp;
      nu[2] = -st;
    } else {
      const double cp = e.cos_fixed, sp = e.sin_fixed;
      const double st = std::sin(t), ct = std::cos(t);
      n[0] = st * cp;
      n[1] = st * sp;
      n[2] = ct;
      nu[0] = -sp;
      nu[1] = cp;
      nu[2] = 0.0;
    }
  }
  static double dot(const double *a, const double *b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  }
  // u . n(t) = A cos(t - t_u) + B: the extremes along the edge's parameter
  static void along(const CellEdge &e, const double *u, double &amp, double &t_u, double &base) {
    if (e.latitude) {
      const double st = e.sin_fixed, ct = e.cos_fixed;
      amp = st * std::sqrt(u[0] * u[0] + u[1] * u[1]);
      t_u = std::atan2(u[1], u[0]);
      base = ct * u[2];
    } else {
      const double A = u[0] * e.cos_fixed + u[1] * e.sin_fixed;  // times sin t
      amp = std::sqrt(A * A + u[2] * u[2]);
      t_u = std::atan2(A, u[2]);
      base = 0.0;
    }
  }
  // t_u + 2 pi k nearest inside [t0, t1], or the nearer end
  static double nearest(double t_u, double t0, double t1) {
    const double two_pi = 2.0 * kPi;
    double t = t_u - two_pi * std::floor((t_u - t0) / two_pi);  // in [t0, t0 + 2 pi)
    if (t <= t1) return t;
    // outside: the end closer in angle
    const double d0 = two_pi - (t - t0), d1 = t - t1;
    return d0 < d1 ? t0 : t1;
  }
  static double max_dot(const CellEdge &e, const double *u) {
    double amp, t_u, base;
    along(e, u, amp, t_u, base);
    const double t = nearest(t_u, e.t0, e.t1);
    return amp * std::cos(t - t_u) + base;
  }

  double edge_flux(const CellEdge &e, const double *u, const FootprintShape &shape, double x_c,
                   const LensGap &gap, double grade = 3.0, bool fine = true) const {
    double amp, t_u, base;
    along(e, u, amp, t_u, base);
    const double scale = e.latitude ? e.sin_fixed : 1.0;  // ds / dt
    // the splits: the nearest points to u and -u, the crossings of the contact
    // circle and of the layer's outer edge (a kink where kappa > 1)
    double split[16];  // at most 8 (16: no false -Warray-bounds from std::sort)
    int ns = 0;
    split[ns++] = e.t0;
    split[ns++] = e.t1;
    const double t_near = nearest(t_u, e.t0, e.t1), t_far = nearest(t_u + kPi, e.t0, e.t1);
    split[ns++] = t_near;
    split[ns++] = t_far;
    const double circles[2] = {x_c, shape.x_max() < 1.0 ? shape.x_max() : -1.0};
    for (int k = 0; k < 2 && amp > 0.0; k++) {
      if (circles[k] < 0.0) continue;
      const double c = (1.0 - circles[k] - base) / amp;  // cos(t - t_u) on the circle
      if (c > -1.0 && c < 1.0) {
        const double d = std::acos(c);
        split[ns++] = nearest(t_u + d, e.t0, e.t1);
        split[ns++] = nearest(t_u - d, e.t0, e.t1);
      }
    }
    std::sort(split, split + ns);
    double total = 0.0;
    for (int k = 0; k + 1 < ns; k++) {
      const double a = split[k], b = split[k + 1];
      if (b - a < 1e-15) continue;
      // inside the contact circle the density is 0
      if (1.0 - (amp * std::cos(0.5 * (a + b) - t_u) + base) <= x_c) continue;
      // grade from the end nearer u or -u, by its angular distance
      const double da = end_distance(amp * std::cos(a - t_u) + base);
      const double db = end_distance(amp * std::cos(b - t_u) + base);
      const bool from_a = da <= db;
      const double h0 = std::max(std::min(da, db), 1e-12) / scale;
      const double L = b - a;
      double s0 = 0.0, s1 = std::min(h0, L);
      while (true) {
        const double lo = from_a ? a + s0 : b - s1, hi = from_a ? a + s1 : b - s0;
        total += gauss(e, u, shape, x_c, gap, lo, hi, fine);
        if (s1 >= L) break;
        s0 = s1;
        s1 = std::min(grade * s1, L);
        if (L - s1 < 0.5 * (s1 - s0)) s1 = L;
      }
    }
    return total * scale;
  }
  static double end_distance(double cos_u) {
    const double c = std::min(std::fabs(cos_u), 1.0);
    return std::sqrt(std::max(0.0, 2.0 * (1.0 - c)));  // ~ the angle, to first order
  }
  double gauss(const CellEdge &e, const double *u, const FootprintShape &shape, double x_c,
               const LensGap &gap, double lo, double hi, bool fine) const {
    const GaussRule r = gauss_legendre(fine ? 8 : 4);
    const double *px = r.x, *pw = r.w;
    const int ng = r.n;
    const double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
    double s = 0.0;
    for (int g = 0; g < ng; g++) {
      double n[3], nu[3];
      point(e, mid + half * px[g], n, nu);
      const double x = 1.0 - dot(u, n);
      const double two_minus_x = 2.0 - x;
      if (x <= x_c || two_minus_x <= 1e-300) continue;
      s -= pw[g] * dot(nu, u) * shape.phi(x, x_c, gap) / (x * two_minus_x);
    }
    return s * half;
  }
};

}  // namespace hearth

#endif
