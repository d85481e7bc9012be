// Kernel tests: eqs. (3)-(12) and the shell step against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "hearth_heat_kernels.h"

using namespace hearth;

namespace {
// Table 1 of the paper (POM, aluminium) and conventions.md section 3.
const double E_pom = 3.2e9, nu_pom = 0.44, lambda_pom = 0.292;
const double E_al = 7.0e10, lambda_al = 237.0, lambda_air = 0.0262;
const double r_p = 0.010;         // 20 mm sphere
const double F_weight = 0.05835;  // m g of one sphere [N]

double rel(double a, double b) { return std::fabs(a - b) / std::fabs(b); }
}  // namespace

TEST(PairMeans, HarmonicForms) {
  EXPECT_DOUBLE_EQ(effective_modulus(2.0, 2.0), 2.0);
  // 2*3.2e9*7e10/(7.32e10) = 6.120218579e9
  EXPECT_NEAR(effective_modulus(E_pom, E_al), 6.120218579e9, 1e0);
  EXPECT_DOUBLE_EQ(effective_radius(r_p, r_p), r_p);
  EXPECT_DOUBLE_EQ(effective_radius_wall(r_p), 0.02);
  // 2*0.292*237/237.292 = 0.583281358
  EXPECT_NEAR(harmonic_conductivity(lambda_pom, lambda_al), 0.583281358, 1e-9);
}

// Eq. 7 with a wall of signed radius R_w (a curved wall changes r_eff): shaft R_w = 25 mm,
// 2*10*25/35 = 14.2857 mm; blade end 5 mm, 2*10*5/15 = 6.6667 mm; the outer
// wall from inside, R_w = -275 mm, 2*10*275/265 = 20.7547 mm; 0 is flat.
TEST(PairMeans, CurvedWalls) {
  EXPECT_NEAR(effective_radius_wall(r_p, 0.025), 0.0142857142857, 1e-12);
  EXPECT_NEAR(effective_radius_wall(r_p, 0.005), 0.0066666666667, 1e-12);
  EXPECT_NEAR(effective_radius_wall(r_p, -0.275), 0.0207547169811, 1e-12);
  EXPECT_DOUBLE_EQ(effective_radius_wall(r_p, 0.0), 0.02);
  // the flat limit from both sides
  EXPECT_NEAR(effective_radius_wall(r_p, 1e6), 0.02, 1e-9);
  EXPECT_NEAR(effective_radius_wall(r_p, -1e6), 0.02, 1e-9);
}

// conventions.md 3: one sphere resting on the aluminium floor.
TEST(VargasMcCarthy, SphereOnFloorCheckValues) {
  const double E_eff = effective_modulus(E_pom, E_al);
  const double r_eff = effective_radius_wall(r_p);
  const ContactConductance h = contact_conductance(
      F_weight, nu_pom, r_eff, E_eff, harmonic_conductivity(lambda_pom, lambda_al), lambda_air);
  EXPECT_LT(rel(contact_radius(F_weight, nu_pom, r_eff, E_eff), 6.133e-5), 1e-4);
  EXPECT_LT(rel(h.solid, 7.154e-5), 2e-4);
  EXPECT_LT(rel(h.gas, 1.529e-2), 5e-4);
  EXPECT_NEAR(h.gas / h.total(), 0.995, 5e-4);
}

// Two equal POM spheres pressed by one weight: r_eff = r = 0.01 m,
// E_eff = E, a = (3*(1-0.1936)*0.05835*0.01/6.4e9)^(1/3) = 6.04196e-5 m,
// H_c = 2*0.292*a = 3.52850e-5 W/K,
// A_g = 2 pi 1e-4 (1 - a^2/2e-4) = 6.28307e-4 m^2,
// l_g = 1e-4 * 0.2146018 / (0.01 - a) = 2.15906e-3 m, H_g = 7.62444e-3 W/K.
TEST(VargasMcCarthy, EqualSpheres) {
  const ContactConductance h = contact_conductance(
      F_weight, nu_pom, effective_radius(r_p, r_p), effective_modulus(E_pom, E_pom),
      harmonic_conductivity(lambda_pom, lambda_pom), lambda_air);
  EXPECT_LT(rel(contact_radius(F_weight, nu_pom, r_p, E_pom), 6.04196e-5), 1e-5);
  EXPECT_LT(rel(h.solid, 3.52850e-5), 1e-5);
  EXPECT_LT(rel(gas_layer_area(r_p, 6.04196e-5), 6.28307e-4), 1e-5);
  EXPECT_LT(rel(gas_layer_length(r_p, 6.04196e-5), 2.15906e-3), 1e-5);
  EXPECT_LT(rel(h.gas, 7.62444e-3), 1e-5);
}

// Paper's lambda x 1000 case (292 W/(m K)) on aluminium:
// lambda_harm = 2*292*237/529 = 261.6408 W/(m K), a as on the floor,
// H_c = 2*261.6408*6.13268e-5 = 3.20911e-2 W/K: now a sizeable part of H.
TEST(VargasMcCarthy, ThousandfoldConductivity) {
  const double lh = harmonic_conductivity(1000 * lambda_pom, lambda_al);
  EXPECT_NEAR(lh, 261.6408, 1e-4);
  const ContactConductance h =
      contact_conductance(F_weight, nu_pom, 0.02, effective_modulus(E_pom, E_al), lh, lambda_air);
  EXPECT_LT(rel(h.solid, 3.20911e-2), 1e-5);
  EXPECT_GT(h.solid / h.total(), 0.6);
}

TEST(VargasMcCarthy, NoForceNoSolidContact) {
  EXPECT_EQ(contact_radius(0.0, nu_pom, 0.02, 1e9), 0.0);
  EXPECT_EQ(contact_radius(-1.0, nu_pom, 0.02, 1e9), 0.0);
  // a_c = 0: H_g = lambda_g 2 pi r^2 / (r (1 - pi/4)) = 2 pi lambda_g r / 0.2146018
  EXPECT_NEAR(gas_conductance(lambda_air, 0.02, 0.0), 2 * kPi * lambda_air * 0.02 / (1 - kPi / 4),
              1e-15);
}

TEST(HeatLoss, SharedByTheBed) {
  // conventions.md 3: 4.04 W/K shared by 606 particles.
  EXPECT_NEAR(heat_loss_conductance(4.04, 606), 6.6667e-3, 1e-7);
  EXPECT_EQ(heat_loss_conductance(4.04, 0), 0.0);
}

TEST(Shells, VolumesAndConductances) {
  for (int n : {1, 3, 10}) {
    double sum = 0;
    for (int k = 0; k < n; k++) sum += shell_volume_fraction(k, n);
    EXPECT_NEAR(sum, 1.0, 1e-14);
  }
  // 10 shells of 1 mm: outer shell fraction (1000-729)/1000.
  EXPECT_DOUBLE_EQ(shell_volume_fraction(9, 10), 0.271);
  // between mid radii 8.5 mm and 9.5 mm: 4 pi 0.292 * 8.5e-3*9.5e-3/1e-3
  EXPECT_NEAR(shell_conductance(8, 10, 0.01, 0.292), 0.29630, 1e-5);
}

TEST(Shells, SingleShellStepIsLumpedBackwardEuler) {
  // n = 1: T' = (C/dt T + S) / (C/dt + G_ext)
  double C = 8.7, T = 300.0, work[4];
  const double G_ext = 0.015, T_w = 343.15, dt = 7.0;
  shell_implicit_step(1, dt, &C, nullptr, G_ext, G_ext * T_w, 0.0, &T, work);
  EXPECT_NEAR(T, (C / dt * 300.0 + G_ext * T_w) / (C / dt + G_ext), 1e-12);
}

TEST(Shells, ImplicitStepConservesEnergyAndIsStable) {
  const int n = 10;
  const double R = 0.01, rho_cp = 1420 * 1460, dt = 50.0;
  std::vector<double> C(n), G(n - 1), T(n, 298.15), work(4 * n);
  const double V = 4.0 / 3.0 * kPi * R * R * R;
  for (int k = 0; k < n; k++) C[k] = rho_cp * V * shell_volume_fraction(k, n);
  // metal-like conductivity: explicit stability would need dt < ~C/G ~ 1e-3 s
  for (int k = 0; k < n - 1; k++) G[k] = shell_conductance(k, n, R, 292.0);
  const double G_ext = 0.03, T_w = 343.15, Q_expl = 0.002;
  for (int step = 0; step < 20; step++) {
    double E0 = 0;
    for (int k = 0; k < n; k++) E0 += C[k] * T[k];
    shell_implicit_step(n, dt, C.data(), G.data(), G_ext, G_ext * T_w, Q_expl, T.data(),
                        work.data());
    double E1 = 0;
    for (int k = 0; k < n; k++) E1 += C[k] * T[k];
    const double in = dt * (G_ext * (T_w - T[n - 1]) + Q_expl);
    EXPECT_NEAR(E1 - E0, in, 1e-9 * std::fabs(in) + 1e-9);
    for (int k = 0; k < n; k++) {
      EXPECT_GE(T[k], 298.15 - 1e-9);
      EXPECT_LE(T[k], T_w + Q_expl / G_ext + 1e-9);
    }
  }
  // Steady state of the implicit scheme: uniform at T_w + Q/G_ext.
  for (int step = 0; step < 2000; step++)
    shell_implicit_step(n, 1e4, C.data(), G.data(), G_ext, G_ext * T_w, Q_expl, T.data(),
                        work.data());
  for (int k = 0; k < n; k++) EXPECT_NEAR(T[k], T_w + Q_expl / G_ext, 1e-6);
}

// ------------------------------------------------- replay: trajectory stitching

#include <algorithm>
#include <random>

#include "hearth_assignment.h"

TEST(Assignment, MatchesBruteForceOnRandomMatrices) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 50; trial++) {
    const size_t N = 1 + trial % 7;
    std::vector<double> cost(N * N);
    for (double &c : cost) c = u(rng);
    std::vector<size_t> perm(N);
    for (size_t i = 0; i < N; i++) perm[i] = i;
    double best = 1e300;
    do {
      double sum = 0.0;
      for (size_t i = 0; i < N; i++) sum += cost[i * N + perm[i]];
      best = std::min(best, sum);
    } while (std::next_permutation(perm.begin(), perm.end()));
    const std::vector<size_t> col = hearth::min_cost_assignment(cost, N);
    std::vector<size_t> sorted(col);
    std::sort(sorted.begin(), sorted.end());
    for (size_t i = 0; i < N; i++) EXPECT_EQ(sorted[i], i);  // a permutation
    double got = 0.0;
    for (size_t i = 0; i < N; i++) got += cost[i * N + col[i]];
    EXPECT_NEAR(got, best, 1e-12);
  }
}

TEST(Assignment, ShiftedPointsFindTheirPartners) {
  // points on a line, the second set shifted by less than half the spacing
  const size_t N = 20;
  std::vector<double> cost(N * N);
  for (size_t i = 0; i < N; i++)
    for (size_t j = 0; j < N; j++) {
      const double d = (double(i) + 0.3) - double((j * 7) % N);
      cost[i * N + j] = d * d;
    }
  const std::vector<size_t> col = hearth::min_cost_assignment(cost, N);
  for (size_t i = 0; i < N; i++) EXPECT_EQ((col[i] * 7) % N, i);
}

// ------------------------------------------------------------ near contacts

namespace {

// The lens written out again as the flux-tube integral over the projected
// disc rho <= R of a sphere of radius R = r_eff facing a plane across the gap
// s, each tube lambda_g (1 / (h + s + l) - 1 / (h + s_c + l)) per area,
// h = R - sqrt(R^2 - rho^2), in the polar angle (rho = R sin theta, smooth up
// to the rim): composite Gauss-Legendre (5 points) on panels graded
// geometrically from the axis, where the integrand is steepest.
double lens_by_quadrature(double lambda_g, double R, double s, double s_c, double l) {
  const double gx[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                        0.9061798459386640};
  const double gw[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                        0.4786286704993665, 0.2369268850561891};
  const double end = 0.5 * kPi;
  double total = 0.0, a = 0.0, b = 1e-7;
  while (a < end) {
    for (int g = 0; g < 5; g++) {
      const double t = 0.5 * (a + b) + 0.5 * (b - a) * gx[g];
      const double rho = R * std::sin(t), h = R * (1.0 - std::cos(t));
      const double drho = R * std::cos(t);
      total += 0.5 * (b - a) * gw[g] * 2.0 * kPi * rho * drho * lambda_g *
               (1.0 / (h + s + l) - 1.0 / (h + s_c + l));
    }
    a = b;
    b = std::fmin(end, a + std::fmin(0.2 * a, 0.01));
  }
  return total;
}

}  // namespace

// The closed form of the lens against its own numerical integration, a
// sphere-plane (r_eff = 2 r) and an equal sphere-sphere pair (r_eff = r) at
// several gaps: to 1e-6 relative (the bound; measured: 1.6e-12).
TEST(NearContact, LensAgainstNumericalIntegration) {
  const double lambda_air = 0.0262, r = 0.01;
  double worst = 0.0;
  for (double r_eff : {2.0 * r, r}) {
    for (double cut : {0.1, 0.4, 1.0}) {
      const double s_c = cut * r;
      const double l = lens_minimum_gap(s_c / r_eff) * r_eff;
      for (double frac : {0.0, 1e-4, 1e-3, 0.01, 0.1, 0.5, 0.9, 0.999}) {
        const double s = frac * s_c;
        const ContactConductance h = near_conductance(lambda_air, r_eff, s, s_c);
        const double ref = lens_by_quadrature(lambda_air, r_eff, s, s_c, l);
        EXPECT_LT(std::fabs(h.gas - ref), 1e-6 * ref) << r_eff << " " << cut << " " << frac;
        worst = std::fmax(worst, std::fabs(h.gas - ref) / ref);
        EXPECT_EQ(h.solid, 0.0);
        EXPECT_DOUBLE_EQ(h.gap_inner, s + l);
        EXPECT_DOUBLE_EQ(h.gap_outer, s_c + l);
      }
    }
  }
  std::printf("lens against quadrature: largest relative difference %.1e\n", worst);
}

// The minimum gap l solves Phi(l/R) - Phi((s_c + l)/R) = 1/(1 - pi/4) (each
// term evaluated here from the integral's closed form written out again).
TEST(NearContact, MinimumGapSolvesContinuity) {
  for (double c : {1e-3, 0.05, 0.2, 0.5, 1.0, 2.0}) {
    const double e = lens_minimum_gap(c);
    const double phi_e = (1 + e) * std::log((1 + e) / e) - 1;
    const double phi_c = (1 + e + c) * std::log((1 + e + c) / (e + c)) - 1;
    EXPECT_NEAR(phi_e - phi_c, 1.0 / (1.0 - kPi / 4.0), 1e-11) << c;
    EXPECT_GT(e, 0.0);
  }
  // near_contact 0.4: equal spheres (c = 0.4) and a flat wall (r_eff = 2 r, c
  // = 0.2); the roots by scipy.optimize.brentq on the same equation
  EXPECT_NEAR(lens_minimum_gap(0.4), 1.6627401117223913e-3, 1e-15);
  EXPECT_NEAR(lens_minimum_gap(0.2), 1.1164191826642444e-3, 1e-15);
}

// Continuous at contact: a near pair at gap -> 0 has the H_g of eqs. 9-11 at
// a_c = 0, a touching one at F_n -> 0 the same; and at the cutoff the lens is
// 0 on both sides, in proportion to the distance from it.
TEST(NearContact, ContinuousAtContactAndAtTheCutoff) {
  const double lambda_air = 0.0262, r = 0.01, E = 1.6e9, nu = 0.44, lambda_p = 0.31;
  for (double r_eff : {2.0 * r, r, 0.7 * r}) {
    const double s_c = 0.4 * r;
    // both sides approach the same value at the rate of their small parameter
    // (a_c / r_eff on the touching side, s / l on the near side)
    const double at_zero = gas_conductance(lambda_air, r_eff, 0.0);
    for (double F_n : {1e-9, 1e-12, 1e-15}) {
      const ContactConductance t = contact_conductance(F_n, nu, r_eff, E, lambda_p, lambda_air);
      EXPECT_NEAR(t.gas, at_zero, 2.0 * t.a_c / r_eff * at_zero) << F_n;
    }
    EXPECT_NEAR(near_conductance(lambda_air, r_eff, 0.0, s_c).gas, at_zero, 1e-12 * at_zero);
    const double l = lens_minimum_gap(s_c / r_eff) * r_eff;
    for (double s : {1e-9, 1e-12, 1e-15})
      EXPECT_NEAR(near_conductance(lambda_air, r_eff, s, s_c).gas, at_zero,
                  2.0 * s / l * at_zero + 1e-13 * at_zero)
          << s;
    // falling monotonically to 0 at the cutoff, linearly near it
    double last = at_zero;
    for (double f = 0.01; f < 1.0; f += 0.01) {
      const double h = near_conductance(lambda_air, r_eff, f * s_c, s_c).gas;
      EXPECT_LT(h, last);
      last = h;
    }
    const double h1 = near_conductance(lambda_air, r_eff, (1 - 1e-4) * s_c, s_c).gas;
    const double h2 = near_conductance(lambda_air, r_eff, (1 - 2e-4) * s_c, s_c).gas;
    EXPECT_GT(h1, 0.0);
    EXPECT_NEAR(h2 / h1, 2.0, 1e-3);
    EXPECT_EQ(near_conductance(lambda_air, r_eff, s_c, s_c).gas, 0.0);
    EXPECT_EQ(near_conductance(lambda_air, r_eff, 2 * s_c, s_c).gas, 0.0);
  }
}

// ------------------------------------------- recordings: older formats read

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "hearth_record.h"

namespace {

ContactsHeader small_header() {
  ContactsHeader h;
  h.model.material.assign(2, Material());
  h.model.material[1] = {0.292, 1460.0, 3.2e9, 0.44};
  h.model.kn.assign(2, std::vector<double>(2, 0.0));
  h.model.kn[1][1] = 8.2e4;
  h.model.lambda_gas = 0.0262;
  h.model.near_cutoff = 0.4;
  h.timestep = 3e-5;
  h.window_start_step = 100;
  RecordedParticle a = {7, 1, 0.01, 0.0059};
  h.particles.push_back(a);
  return h;
}

std::string file_bytes(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

// Recordings of format 4 (before the facet groups) read without groups, of
// format 3 (before the near contacts) also with near_cutoff 0: the same
// header written as 5 (no walls), the group count and then near_cutoff cut
// out and the magic's version set back.
TEST(Record, OlderFormatsReadWithoutWhatTheyLack) {
  const ContactsHeader h = small_header();
  const std::string v5 = testing::TempDir() + "rec5.contacts",
                    v4 = testing::TempDir() + "rec4.contacts",
                    v3 = testing::TempDir() + "rec3.contacts";
  {
    BinaryFile f(v5, "wb");
    write_contacts_header(f, h);
    f.close();
  }
  // written as 6: its open flag (the last 4 bytes) cut out, read as 5
  std::string bytes = file_bytes(v5);
  bytes = bytes.substr(0, bytes.size() - 4);
  bytes[15] = '5';
  std::ofstream(v5, std::ios::binary) << bytes;
  const size_t near_at = 16 + 3 * 4 + 3 * 8 + 4 * 4;            // after loss_exposed_only
  const size_t groups_at = near_at + 8 + sizeof(Material) + 8;  // after kn (one type, no walls)
  std::string four = bytes.substr(0, groups_at) + bytes.substr(groups_at + 4);
  four[15] = '4';
  std::ofstream(v4, std::ios::binary) << four;
  std::string three = four.substr(0, near_at) + four.substr(near_at + 8);
  three[15] = '3';
  std::ofstream(v3, std::ios::binary) << three;
  BinaryFile f5(v5, "rb"), f4(v4, "rb"), f3(v3, "rb");
  const ContactsHeader r5 = read_contacts_header(f5), r4 = read_contacts_header(f4),
                       r3 = read_contacts_header(f3);
  EXPECT_EQ(r5.model.near_cutoff, 0.4);
  EXPECT_EQ(r4.model.near_cutoff, 0.4);
  EXPECT_TRUE(r4.model.facets.empty());
  EXPECT_EQ(r4.window_start_step, 100);
  EXPECT_EQ(r3.model.near_cutoff, 0.0);
  EXPECT_EQ(r3.model.lambda_gas, 0.0262);
  EXPECT_EQ(r3.window_start_step, 100);
  ASSERT_EQ(r3.particles.size(), 1u);
  EXPECT_EQ(r3.particles[0].tag, 7);
  three[15] = '2';
  std::ofstream(v3, std::ios::binary) << three;
  BinaryFile f2(v3, "rb");
  EXPECT_THROW(read_contacts_header(f2), RecordError);
}

// An open recording (a fed floor) survives the file: the header's feed,
// reference and start positions; a frame's joined, gone and logged
// particles, and its per-atom arrays sized by the particles present after
// them.  Its states keep the whole ledger and each particle's step seen and
// logged flag; a closed state of format 2 still reads.
TEST(Record, OpenRecordingsRoundTrip) {
  ContactsHeader h = small_header();
  h.open = true;
  h.T_feed = 320.0;
  h.T_ref = 298.15;
  h.x0 = {0.1, 0.2, 0.3};
  ContactFrame fr;
  fr.step = 200;
  fr.dt = 3e-3;
  RecordedParticle b = {9, 1, 0.01, 0.0059}, c = {11, 1, 0.01, 0.0059};
  fr.joined = {b, c};
  fr.left = {7};
  fr.logged = {9};
  fr.x = {1, 2, 3, 4, 5, 6};  // the two present: 9 and 11
  WallContactEntry w = {9, 0, 0.05};
  fr.walls.push_back(w);
  ThermalWall floor = {1, true, 343.15, 0.0};
  h.model.walls.push_back(floor);
  const std::string path = testing::TempDir() + "open.contacts";
  {
    BinaryFile f(path, "wb");
    write_contacts_header(f, h);
    write_frame(f, fr, FrameLayout(h));
    f.close();
  }
  BinaryFile f(path, "rb");
  const ContactsHeader r = read_contacts_header(f);
  EXPECT_TRUE(r.open);
  EXPECT_EQ(r.T_feed, 320.0);
  EXPECT_EQ(r.T_ref, 298.15);
  ASSERT_EQ(r.x0.size(), 3u);
  EXPECT_EQ(r.x0[2], 0.3);
  ContactFrame back;
  size_t natoms = r.particles.size();
  ASSERT_TRUE(read_frame(f, natoms, FrameLayout(r), back));
  EXPECT_EQ(natoms, 2u);
  ASSERT_EQ(back.joined.size(), 2u);
  EXPECT_EQ(back.joined[1].tag, 11);
  ASSERT_EQ(back.left.size(), 1u);
  EXPECT_EQ(back.left[0], 7);
  ASSERT_EQ(back.logged.size(), 1u);
  EXPECT_EQ(back.logged[0], 9);
  ASSERT_EQ(back.x.size(), 6u);
  EXPECT_EQ(back.x[5], 6.0);
  ASSERT_EQ(back.walls.size(), 1u);
  EXPECT_EQ(back.walls[0].tag, 9);

  ShellState s;
  s.step = 200;
  s.nshells = 2;
  s.nwall = 1;
  s.open = true;
  s.ledger.assign(EnergyLedger::size(1), 0.0);
  s.ledger.back() = 5.0;
  s.tags = {9, 11};
  s.T = {300, 301, 302, 303};
  s.seen = {150, 200};
  s.logged = {1, 0};
  const std::string state = testing::TempDir() + "open.state";
  write_state(state, s);
  const ShellState t = read_state(state);
  EXPECT_TRUE(t.open);
  ASSERT_EQ(t.ledger.size(), s.ledger.size());
  EXPECT_EQ(t.ledger.back(), 5.0);
  EXPECT_EQ(t.seen[1], 200);
  EXPECT_EQ(t.logged[0], 1);
  EXPECT_EQ(t.T[3], 303.0);
  // a closed state of format 2: no open flag, the batch ledger
  s.open = false;
  s.ledger.assign(EnergyLedger::batch_size(1), 1.5);
  write_state(state, s);
  std::string bytes = file_bytes(state);
  const size_t open_at = 16 + 8 + 4 * 4 + 8;
  bytes = bytes.substr(0, open_at) + bytes.substr(open_at + 4);
  bytes[14] = '2';
  std::ofstream(state, std::ios::binary) << bytes;
  const ShellState v2 = read_state(state);
  EXPECT_FALSE(v2.open);
  EXPECT_EQ(v2.ledger.size(), static_cast<size_t>(EnergyLedger::batch_size(1)));
  EXPECT_EQ(v2.T[2], 302.0);
  bytes[14] = '9';
  std::ofstream(state, std::ios::binary) << bytes;
  EXPECT_THROW(read_state(state), RecordError);
}

// Facet groups (wall_facets) survive the file: the header's groups, each
// frame's group per wall contact, and a contact's conductance from its
// group's radius (eq. 7 convex, r_eff = 2 r R / (r + R)).
TEST(Record, FacetGroupsRoundTrip) {
  ContactsHeader h = small_header();
  ThermalWall blades = {1, true, 343.15, 0.0};
  h.model.walls.push_back(blades);
  FacetGroup ends = {0, 0.005};
  h.model.facets.push_back(ends);
  ContactFrame fr;
  fr.step = 200;
  fr.dt = 3e-3;
  WallContactEntry face = {7, 0, 0.05}, end = {7, 0, 0.05};
  fr.walls.push_back(face);
  fr.walls.push_back(end);
  fr.wall_group.push_back(0);
  fr.wall_group.push_back(1);
  const std::string path = testing::TempDir() + "groups.contacts";
  {
    BinaryFile f(path, "wb");
    write_contacts_header(f, h);
    write_frame(f, fr, FrameLayout(h));
    f.close();
  }
  BinaryFile f(path, "rb");
  const ContactsHeader r = read_contacts_header(f);
  ASSERT_EQ(r.model.facets.size(), 1u);
  EXPECT_EQ(r.model.facets[0].wall, 0);
  EXPECT_EQ(r.model.facets[0].radius, 0.005);
  ContactFrame back;
  size_t natoms = r.particles.size();
  ASSERT_TRUE(read_frame(f, natoms, FrameLayout(r), back));
  ASSERT_EQ(back.wall_group.size(), 2u);
  EXPECT_EQ(back.wall_group[0], 0);
  EXPECT_EQ(back.wall_group[1], 1);
  EXPECT_FALSE(read_frame(f, natoms, FrameLayout(r), back));
  // the end's conductance is that of a flat wall with r_eff = 2 r R/(r + R)
  const double r_p = 0.01, R = 0.005, F = 0.05;
  const ContactConductance at_end = r.model.wall_contact(1, r_p, 0, F, 1);
  const ContactConductance at_face = r.model.wall_contact(1, r_p, 0, F, 0);
  const Material &m = r.model.material[1];
  const ContactConductance expect =
      contact_conductance(F, m.nu, 2.0 * r_p * R / (r_p + R), effective_modulus(m.E, m.E),
                          harmonic_conductivity(m.lambda, m.lambda), r.model.lambda_gas);
  EXPECT_NEAR(at_end.gas, expect.gas, 1e-12 * expect.gas);
  EXPECT_NEAR(at_end.solid, expect.solid, 1e-12 * expect.solid);
  EXPECT_LT(at_end.gas, 0.5 * at_face.gas);  // r_eff 6.7 mm against 20 mm
  // a frame without its groups does not match the layout
  fr.wall_group.pop_back();
  BinaryFile g(path + ".bad", "wb");
  write_contacts_header(g, h);
  EXPECT_THROW(write_frame(g, fr, FrameLayout(h)), RecordError);
}
