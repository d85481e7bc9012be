// The shared bed step (hearth::bed_step, physics/hearth_bed_step.h), which
// fix heat/shells and hearth-replay both call, against values computed by
// hand for one-shell particles (backward Euler of one node).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hearth_bed_step.h"

using namespace hearth;

namespace {

const double kMass = 0.01, kCp = 1000.0;  // C = m c_p = 10 J/K
const double kDt = 0.1;                   // [s]
const double kTwall = 350.0;

// One shell per particle, one heated wall (its material: type 1).
ThermalModel one_shell_model() {
  ThermalModel m;
  m.nshells = 1;
  m.material.assign(2, Material());
  const Material mat = {0.3, kCp, 3.2e9, 0.44};
  m.material[1] = mat;
  const ThermalWall w = {1, true, kTwall, 0.0};
  m.walls.push_back(w);
  return m;
}

struct Bed {
  std::vector<double> T, rows;
  std::vector<BedParticle> particles;
  Bed(const std::vector<double> &T0, int cols) : T(T0), rows(T0.size() * cols, -1.0) {
    for (size_t i = 0; i < T.size(); i++) {
      const BedParticle p = {1, 0.01, kMass, &T[i], NULL, NULL, &rows[i * cols]};
      particles.push_back(p);
    }
  }
};

}  // namespace

// Two particles in contact (H = 0.01 + 0.02 W/K), particle 0 also on the wall
// (H = 0.003 + 0.004 W/K): the pair flow explicit with the old temperatures,
// the wall implicit in the new surface temperature.
TEST(BedStep, PairAndWallByHand) {
  const ThermalModel m = one_shell_model();
  const int cols = flow_columns(1);
  Bed bed(std::vector<double>{300.0, 310.0}, cols);
  BedContacts c;
  const BedPair pair = {0, 1, true, {0.01, 0.02}, {1.0, 0.0, 0.0}};
  c.pairs.push_back(pair);
  const BedWallContact wall = {0, 0, {0.003, 0.004}, {0.0, 0.0, -1.0}};
  c.walls.push_back(wall);
  const std::vector<int> members{0, 1};
  const std::vector<double> loss(2, 0.0);
  EnergyLedger ledger(1);
  double stats[CONTACT_STATS] = {0.0, 0.0, 0.0, 0.0};
  std::vector<double> g;
  RadialStep step(m);
  step.begin(2, 0, kDt);
  EXPECT_EQ(bed_step(m, step, kDt, bed.particles, members, c, loss, ledger, stats, g), 1u);

  // Q_pp = 0.03 W/K * 10 K = 0.3 W into particle 0, out of particle 1
  const double T0_new = (10.0 * 300.0 + kDt * (0.007 * kTwall + 0.3)) / (10.0 + kDt * 0.007);
  const double T1_new = 310.0 - kDt * 0.3 / 10.0;
  EXPECT_NEAR(bed.T[0], T0_new, 1e-12);
  EXPECT_NEAR(bed.T[1], T1_new, 1e-12);
  EXPECT_NEAR(T1_new, 309.997, 1e-12);
  // flows: the wall's parts at the new temperature, the pair's parts
  EXPECT_NEAR(bed.rows[0], 0.003 * (kTwall - T0_new), 1e-14);
  EXPECT_NEAR(bed.rows[1], 0.004 * (kTwall - T0_new), 1e-14);
  EXPECT_NEAR(bed.rows[flow_column(1, FLOW_PP_SOLID)], 0.1, 1e-14);
  EXPECT_NEAR(bed.rows[flow_column(1, FLOW_PP_GAS)], 0.2, 1e-14);
  EXPECT_NEAR(bed.rows[cols + flow_column(1, FLOW_PP_SOLID)], -0.1, 1e-14);
  EXPECT_EQ(bed.rows[flow_column(1, FLOW_WALL_CONTACTS)], 1.0);
  EXPECT_EQ(bed.rows[cols + flow_column(1, FLOW_WALL_CONTACTS)], 0.0);
  EXPECT_EQ(bed.rows[cols + flow_column(1, FLOW_PAIR_CONTACTS)], 1.0);
  // statistics of the update
  EXPECT_NEAR(stats[STAT_PAIR_CONDUCTANCE], 0.03, 1e-15);
  EXPECT_EQ(stats[STAT_PAIR_CONTACTS], 1.0);
  EXPECT_NEAR(stats[STAT_WALL_CONDUCTANCE], 0.007, 1e-15);
  EXPECT_EQ(stats[STAT_WALL_CONTACTS], 1.0);
  // ledger: gross |H dT| dt, net pair exchange 0, the wall's heat, stored = sum C dT
  typedef EnergyLedger E;
  EXPECT_NEAR(ledger.slot[E::PP_GROSS], 0.3 * kDt, 1e-15);
  EXPECT_NEAR(ledger.slot[E::PP_NET], 0.0, 1e-15);
  EXPECT_NEAR(ledger.wall[0], 0.007 * (kTwall - T0_new) * kDt, 1e-14);
  EXPECT_NEAR(ledger.slot[E::STORED], 10.0 * (T0_new - 300.0) + 10.0 * (T1_new - 310.0), 1e-10);
  EXPECT_NEAR(ledger_closure(ledger), 0.0, 1e-12);
}

// A pair with a ghost partner (both false) adds to particle 0 only and counts
// half in the statistics and the gross exchange (its other owner adds the
// other half); a wall contact of a particle that is not a member is left over.
TEST(BedStep, GhostPairAndLeftoverContact) {
  ThermalModel m = one_shell_model();
  m.alpha_A = 0.0;
  const int cols = flow_columns(1);
  Bed bed(std::vector<double>{300.0, 320.0}, cols);
  BedContacts c;
  const BedPair pair = {0, 1, false, {0.01, 0.0}, {1.0, 0.0, 0.0}};
  c.pairs.push_back(pair);
  const BedWallContact wall = {1, 0, {0.003, 0.004}, {0.0, 0.0, -1.0}};
  c.walls.push_back(wall);
  const std::vector<int> members{0};  // particle 1 is a ghost
  const std::vector<double> loss(1, 0.0);
  EnergyLedger ledger(1);
  double stats[CONTACT_STATS] = {0.0, 0.0, 0.0, 0.0};
  std::vector<double> g;
  RadialStep step(m);
  step.begin(1, 0, kDt);
  EXPECT_EQ(bed_step(m, step, kDt, bed.particles, members, c, loss, ledger, stats, g), 0u);
  EXPECT_NEAR(bed.T[0], 300.0 + kDt * 0.01 * 20.0 / 10.0, 1e-12);
  EXPECT_EQ(bed.T[1], 320.0);  // the ghost is not stepped
  EXPECT_NEAR(stats[STAT_PAIR_CONDUCTANCE], 0.005, 1e-15);
  EXPECT_EQ(stats[STAT_PAIR_CONTACTS], 0.5);
  EXPECT_NEAR(ledger.slot[EnergyLedger::PP_GROSS], 0.5 * 0.2 * kDt, 1e-15);
}

// The loss term: a member's loss conductance enters implicitly (eq. 12).
TEST(BedStep, LossImplicit) {
  ThermalModel m = one_shell_model();
  m.T_ambient = 290.0;
  const int cols = flow_columns(1);
  Bed bed(std::vector<double>{300.0}, cols);
  BedContacts c;
  const std::vector<int> members{0};
  const std::vector<double> loss(1, 0.05);
  EnergyLedger ledger(1);
  double stats[CONTACT_STATS] = {0.0, 0.0, 0.0, 0.0};
  std::vector<double> g;
  RadialStep step(m);
  step.begin(1, 0, kDt);
  bed_step(m, step, kDt, bed.particles, members, c, loss, ledger, stats, g);
  const double T_new = (10.0 * 300.0 + kDt * 0.05 * 290.0) / (10.0 + kDt * 0.05);
  EXPECT_NEAR(bed.T[0], T_new, 1e-12);
  EXPECT_NEAR(ledger.slot[EnergyLedger::LOSS], 0.05 * (T_new - 290.0) * kDt, 1e-14);
  EXPECT_NEAR(ledger_closure(ledger), 0.0, 1e-12);
}

// The cells' pair-flow table is zeroed row by row, only where the last
// update's pairs wrote: an update whose pairs touch other particles than the
// update before gives, to the bit, what a fresh CellStep gives from the same
// state (no stale pair flow into particles without a pair now).
TEST(BedStep, CellStepForgetsTheLastUpdatesPairs) {
  ThermalModel m = one_shell_model();
  m.nshells = 3;
  const int n_c = 12, n = 4, cols = flow_columns(1);
  CellStep first(m, n_c, m.nshells);
  const int nodes = first.nodes();
  std::vector<double> nodes_T(n * nodes), shells(n * m.nshells), rows(n * cols), q(4 * n, 0.0);
  std::vector<BedParticle> particles;
  for (int i = 0; i < n; i++) {
    for (int k = 0; k < nodes; k++) nodes_T[i * nodes + k] = 300.0 + 5.0 * i + 0.01 * k;
    q[4 * i] = 1.0;  // the body frame is the space frame
    const BedParticle p = {
        1, 0.01, kMass, &shells[i * m.nshells], &nodes_T[i * nodes], &q[4 * i], &rows[i * cols]};
    particles.push_back(p);
  }
  const ContactConductance h = {0.01, 0.02, 2e-4, 0.0, 0.0};
  const BedPair p01 = {0, 1, true, h, {1.0, 0.0, 0.0}}, p23 = {2, 3, true, h, {0.0, 1.0, 0.0}};
  const BedPair p12 = {1, 2, true, h, {0.0, 0.0, 1.0}};
  const std::vector<int> members{0, 1, 2, 3};
  const std::vector<double> loss(n, 0.0);
  double stats[CONTACT_STATS] = {0.0, 0.0, 0.0, 0.0};
  std::vector<double> g;
  EnergyLedger ledger(1);
  BedContacts c;
  c.pairs = {p01, p23};
  first.begin(n, 1, kDt);
  bed_step(m, first, kDt, particles, members, c, loss, ledger, stats, g);
  const std::vector<double> after_first = nodes_T;
  c.pairs = {p12};  // particles 0 and 3 have no pair now
  first.begin(n, 2, kDt);
  bed_step(m, first, kDt, particles, members, c, loss, ledger, stats, g);
  const std::vector<double> reused = nodes_T;
  nodes_T = after_first;
  CellStep fresh(m, n_c, m.nshells);
  fresh.last_conduct = 1;  // as `first` was before its second update
  fresh.begin(n, 2, kDt);
  bed_step(m, fresh, kDt, particles, members, c, loss, ledger, stats, g);
  int differ = 0;
  for (size_t k = 0; k < nodes_T.size(); k++) differ += nodes_T[k] != reused[k];
  EXPECT_EQ(differ, 0);
  // the first update heated particle 0's cell facing its partner (5 K hotter)
  const int facing = first.surface() + first.geometry().cell_of(1.0, 0.0, 0.0);
  EXPECT_GT(after_first[facing] - (300.0 + 0.01 * facing), 1e-4);
}
