// Contact heat transfer and intra-particle conduction: the physics of the
// hearth plugin as stateless inline functions, each with its equation.
//
// Equation numbers refer to Hilse et al., Processes 11 (2023) 3257
// (../shared/reference/paper.md), which uses the model of Vargas & McCarthy
// (AIChE J. 47, 2001).  Readings the paper leaves open follow
// ../shared/reference/conventions.md section 3.  SI units throughout.
#ifndef HEARTH_HEAT_KERNELS_H
#define HEARTH_HEAT_KERNELS_H

#include <cmath>

namespace hearth {

const double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------- pair means

// Eq. (6)-(8) share one form: 2 a b / (a + b).
inline double pair_harmonic_mean(double a, double b) { return 2.0 * a * b / (a + b); }

// Eq. (6): effective Young's modulus of the pair [Pa].
inline double effective_modulus(double E_i, double E_j) { return pair_harmonic_mean(E_i, E_j); }

// Eq. (7): effective radius of two spheres [m].
inline double effective_radius(double r_i, double r_j) { return pair_harmonic_mean(r_i, r_j); }

// Eq. (7) with r_j -> infinity (flat wall): r_eff = 2 r_i.
inline double effective_radius_wall(double r_i) { return 2.0 * r_i; }

// Eq. (7) for a curved wall of signed radius R_w [m]: R_w > 0 convex (the
// particle outside, e.g. the shaft), r_eff = 2 r_i R_w / (r_i + R_w);
// R_w < 0 concave (the particle inside, e.g. the outer wall), the same form
// with the signed radius, r_eff = 2 r_i |R_w| / (|R_w| - r_i), which needs
// |R_w| > r_i; R_w = 0 means flat.  A cylinder is curved in one direction
// only; like the paper's eq. 7 for spheres, its radius of cross-section
// curvature is used.
inline double effective_radius_wall(double r_i, double R_w) {
  return R_w == 0.0 ? effective_radius_wall(r_i) : 2.0 * r_i * R_w / (r_i + R_w);
}

// Eq. (8): harmonic-mean conductivity of the pair [W/(m K)].
inline double harmonic_conductivity(double lambda_i, double lambda_j) {
  return pair_harmonic_mean(lambda_i, lambda_j);
}

// ------------------------------------------------------- contact conductance

// Eq. (5): contact radius [m] from the elastic normal force F_n [N]
// (conventions 3: k_n * delta, not the overlap), the particle's Poisson
// ratio nu, r_eff [m] and E_eff [Pa].
inline double contact_radius(double F_n, double nu, double r_eff, double E_eff) {
  if (F_n <= 0.0) return 0.0;
  return std::cbrt(3.0 * (1.0 - nu * nu) * F_n * r_eff / (2.0 * E_eff));
}

// Eq. (4): solid contact conductance H_c [W/K].
inline double solid_conductance(double lambda_harm, double a_c) { return 2.0 * lambda_harm * a_c; }

// Eq. (10): area of the gas layer around the contact [m^2]; r = r_eff.
inline double gas_layer_area(double r, double a_c) {
  const double q = a_c / r;
  return 2.0 * kPi * r * r * (1.0 - 0.5 * q * q);
}

// Eq. (11): mean length of the heat path through the gas layer [m]; r = r_eff.
inline double gas_layer_length(double r, double a_c) {
  return r * r * (1.0 - 0.25 * kPi) / (r - a_c);
}

// Eq. (9): gas-layer conductance H_g [W/K].
inline double gas_conductance(double lambda_gas, double r, double a_c) {
  return lambda_gas * gas_layer_area(r, a_c) / gas_layer_length(r, a_c);
}

// Eq. (3): the two parts of one contact's conductance, H = H_c + H_g [W/K].
// A near contact (surfaces apart by a gap, below) has H_c = 0, its lens in
// H_g, and the lens's two tube offsets (s + l, s_c + l) for its footprint.
struct ContactConductance {
  double solid;  // H_c
  double gas;    // H_g
  double a_c;    // the contact radius of eq. 5 [m] (the gas layer's inner edge, hearth_footprint.h)
  double gap_inner;  // near contact: s + l [m]; 0 touching
  double gap_outer;  // near contact: s_c + l [m]; 0 touching
  double total() const { return solid + gas; }
  bool near() const { return gap_inner > 0.0; }
};

// Eq. (3)-(11) for one contact.  Which parts count is chosen by the caller
// (the paper's Fig. 11 switches); this returns both.
inline ContactConductance contact_conductance(double F_n, double nu, double r_eff, double E_eff,
                                              double lambda_harm, double lambda_gas) {
  const double a_c = contact_radius(F_n, nu, r_eff, E_eff);
  ContactConductance h;
  h.solid = solid_conductance(lambda_harm, a_c);
  h.gas = gas_conductance(lambda_gas, r_eff, a_c);
  h.a_c = a_c;
  h.gap_inner = h.gap_outer = 0.0;
  return h;
}

// ------------------------------------------- near contacts (our extension)
//
// Gas conduction between surfaces that do not touch (fix heat/shells
// near_contact; the paper's model, as printed, has none).  The reading of
// eqs. 9-11: a sphere of radius R = r_eff facing a plane.  Heat crosses the
// gas in flux tubes parallel to the axis (as the particle-fluid-particle
// model of Cheng et al. 1999 and Zhou, Yu & Zulli 2009, without the solid's
// share of the path): at the distance rho <= R from the axis the tube's
// length is the local gap h(rho) = s + R - sqrt(R^2 - rho^2) plus l, and it
// carries lambda_g / (h + l) per projected area.  With x = 1 - cos theta
// (rho = R sin theta) and sigma = (s + l) / R,
//   H_tube(s) = 2 pi lambda_g R Phi(sigma),  Phi(sigma) = (1 + sigma) ln(1 + 1/sigma) - 1.
// Two choices make it continuous:
//   - at the cutoff gap s_c the lens ends without a jump:
//       H_near(s) = H_tube(s) - H_tube(s_c) for 0 <= s < s_c, 0 beyond;
//   - at contact it meets eqs. 9-11: H_near(0) = H_g(a_c = 0) = 2 pi lambda_g R / (1 - pi/4),
//     which fixes l (lens_minimum_gap): the equivalent minimum gap of the
//     printed model's mean path (about 0.002-0.004 R; a touching contact's
//     a_c -> 0 as its overlap does, so H is continuous through the touch).

// Phi(sigma) = (1 + sigma) ln(1 + 1/sigma) - 1: the tube integral
// int_0^1 (1 - x) / (sigma + x) dx.
inline double lens_profile(double sigma) { return (1.0 + sigma) * std::log1p(1.0 / sigma) - 1.0; }

// Eqs. 9-11 at a_c = 0 over 2 pi lambda_g r: 1 / (1 - pi/4).
inline double gas_layer_at_contact() { return 1.0 / (1.0 - 0.25 * kPi); }

// l / R for a cutoff ratio c = s_c / R > 0: the root of
// Phi(e) - Phi(e + c) = 1 / (1 - pi/4) (unique: the left side falls
// monotonically from infinity to 0).  Newton in ln e from the small-e
// asymptote Phi(e) ~ -ln e - 1, to relative 1e-14.
inline double lens_minimum_gap(double c) {
  const double target = gas_layer_at_contact();
  double e = std::exp(-(target + lens_profile(c)) - 1.0);
  for (int it = 0; it < 60; it++) {
    const double f = lens_profile(e) - lens_profile(e + c) - target;
    // d/d(ln e): e (Phi'(e) - Phi'(e + c)), Phi'(s) = ln(1 + 1/s) - 1/s
    const double d1 = std::log1p(1.0 / e) - 1.0 / e;
    const double d2 = std::log1p(1.0 / (e + c)) - 1.0 / (e + c);
    const double step = f / (e * (d1 - d2));
    e *= std::exp(-std::max(-2.0, std::min(2.0, step)));
    if (std::fabs(step) < 1e-14) break;
  }
  return e;
}

// The lens of a near contact [W/K] (gas only): gap s [m] between the
// surfaces, cutoff gap s_c [m], r = r_eff of eq. 7, e = l / r its minimum
// gap (lens_minimum_gap(s_c / r)); 0 at s >= s_c.
inline ContactConductance near_conductance(double lambda_gas, double r, double s, double s_c,
                                           double e) {
  ContactConductance h = {0.0, 0.0, 0.0, 0.0, 0.0};
  if (!(s < s_c) || s_c <= 0.0) return h;
  if (s < 0.0) s = 0.0;
  const double l = e * r;
  h.gas = 2.0 * kPi * lambda_gas * r * (lens_profile((s + l) / r) - lens_profile((s_c + l) / r));
  h.gap_inner = s + l;
  h.gap_outer = s_c + l;
  return h;
}

// The same with its minimum gap solved on the spot.
inline ContactConductance near_conductance(double lambda_gas, double r, double s, double s_c) {
  return near_conductance(lambda_gas, r, s, s_c, s_c > 0.0 ? lens_minimum_gap(s_c / r) : 0.0);
}

// ------------------------------------------------------------------ heat loss

// Eq. (12), loss part: one bed-wide alpha*A [W/K] shared equally by the
// n_particles of the bed (conventions 3); returns the per-particle share.
inline double heat_loss_conductance(double alpha_A_bed, long n_particles) {
  return n_particles > 0 ? alpha_A_bed / static_cast<double>(n_particles) : 0.0;
}

// Multilayer beds (our reading; the paper's bed is one layer, where every particle is exposed):
// with heat_loss_share exposed the bed-wide alpha*A goes to the particles
// exposed to the gas above the bed only.  Particle j covers particle i, in
// contact, when the line from i's centre to j's rises more than
// kCoverElevationDeg above the horizontal: dz > sin(30 deg) (r_i + r_j).
// A particle nested on a layer below rises 45-55 deg, a neighbour in the
// same layer about 0 deg.
const double kCoverElevationDeg = 30.0;

inline bool covers(double dz, double r_i, double r_j) {
  return dz > std::sin(kCoverElevationDeg * kPi / 180.0) * (r_i + r_j);
}

// ------------------------------------------------------ radial shell model
//
// A sphere of radius R in n concentric shells of equal thickness dr = R/n,
// shell k = 0 (core) ... n-1 (surface).  Each shell is one control volume
// with its temperature at the mid radius m_k = (k + 1/2) dr; the surface
// shell's temperature is the particle's surface temperature, and all
// contact and loss heat enters and leaves through it (conventions 3).

// Volume fraction of shell k: ((k+1)^3 - k^3) / n^3.
inline double shell_volume_fraction(int k, int n) {
  const double a = k, b = k + 1.0, nn = n;
  return (b * b * b - a * a * a) / (nn * nn * nn);
}

// Conductance [W/K] between the mid radii of shells k and k+1: steady
// conduction through a spherical shell between radii m_k < m_{k+1},
// G = 4 pi lambda m_k m_{k+1} / (m_{k+1} - m_k).
inline double shell_conductance(int k, int n, double R, double lambda) {
  const double dr = R / n;
  const double m_in = (k + 0.5) * dr, m_out = (k + 1.5) * dr;
  return 4.0 * kPi * lambda * m_in * m_out / (m_out - m_in);
}

// One backward-Euler step of the shell temperatures T[0..n-1] over dt [s]:
//   C_k (T_k' - T_k)/dt = G_{k-1}(T_{k-1}' - T_k') + G_k (T_{k+1}' - T_k')
//                         + [k = n-1] (S - G_ext T_k' + Q_expl)
// with C[k] [J/K] the shell heat capacities, G[k] (k < n-1) the inter-shell
// conductances, G_ext [W/K] the sum of implicit boundary conductances (walls,
// loss) acting on the surface shell, S [W] their source sum
// (sum G_j T_j), Q_expl [W] an explicit surface heat flow (particle-particle
// exchange, evaluated with old temperatures so the pair flux is
// antisymmetric).  Unconditionally stable: the matrix is an M-matrix.
// Thomas algorithm in two parts: the elimination of rows 0..n-2 depends on
// C, G and dt only (shell_factor, reusable while they stay), the rest on the
// boundary terms (shell_solve).

// c_prime[k], inv_denom[k] (k < n-1): the modified super-diagonal and the
// inverse pivots of rows 0..n-2; c_dt[k] (k < n) = C[k] / dt, so that a step
// divides once (its last pivot), not once per shell.
inline void shell_factor(int n, double dt, const double *C, const double *G, double *c_prime,
                         double *inv_denom, double *c_dt) {
  for (int k = 0; k < n; k++) c_dt[k] = C[k] / dt;
  for (int k = 0; k < n - 1; k++) {
    const double g_lo = k > 0 ? G[k - 1] : 0.0;
    const double diag = c_dt[k] + g_lo + G[k];
    const double denom = k == 0 ? diag : diag - (-g_lo) * c_prime[k - 1];
    inv_denom[k] = 1.0 / denom;
    c_prime[k] = -G[k] * inv_denom[k];
  }
}

// The step itself with the factors of shell_factor; d_prime: n doubles of
// scratch.  T is overwritten.
inline void shell_solve(int n, const double *c_dt, const double *G, const double *c_prime,
                        const double *inv_denom, double G_ext, double S, double Q_expl, double *T,
                        double *d_prime) {
  for (int k = 0; k < n - 1; k++) {
    const double rhs = c_dt[k] * T[k];
    d_prime[k] = k == 0 ? rhs * inv_denom[0] : (rhs + G[k - 1] * d_prime[k - 1]) * inv_denom[k];
  }
  const int k = n - 1;
  const double g_lo = k > 0 ? G[k - 1] : 0.0;
  const double diag = c_dt[k] + g_lo + G_ext;
  const double rhs = c_dt[k] * T[k] + S + Q_expl;
  T[k] = k == 0 ? rhs / diag : (rhs + g_lo * d_prime[k - 1]) / (diag + g_lo * c_prime[k - 1]);
  for (int j = n - 2; j >= 0; j--) T[j] = d_prime[j] - c_prime[j] * T[j + 1];
}

// Both parts at once; work[] needs 4n doubles.
inline void shell_implicit_step(int n, double dt, const double *C, const double *G, double G_ext,
                                double S, double Q_expl, double *T, double *work) {
  shell_factor(n, dt, C, G, work, work + n, work + 3 * n);
  shell_solve(n, work + 3 * n, G, work, work + n, G_ext, S, Q_expl, T, work + 2 * n);
}

}  // namespace hearth

#endif
