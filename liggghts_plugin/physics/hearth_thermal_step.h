// One thermal update of the bed, shared by fix heat/shells (coupled to the
// LIGGGHTS mechanics) and hearth-replay (recorded contacts replayed): the
// material tables, the conductance of a contact from its normal force, one
// particle's implicit shell step and the energy ledger.  No LIGGGHTS types
// here, so both programs run literally the same code.
//
// Equations: hearth_heat_kernels.h (Hilse et al. 2023, eqs. 3-12).
#ifndef HEARTH_THERMAL_STEP_H
#define HEARTH_THERMAL_STEP_H

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "hearth_heat_kernels.h"
#include "hearth_outputs.h"

namespace hearth {

// Thermal material data of one atom type.
struct Material {
  double lambda;  // thermal conductivity [W/(m K)]
  double cp;      // specific heat capacity [J/(kg K)]
  double E;       // Young's modulus [Pa]
  double nu;      // Poisson ratio [-]
};

// A heat partner of the particles: one mesh wall, or one primitive wall or
// one height zone of it.
struct ThermalWall {
  int type;            // wall material (atom type)
  bool heated;         // has a temperature; otherwise adiabatic
  double temperature;  // [K]
  double radius;       // signed curvature radius of eq. 7 [m]: > 0 convex, < 0 concave, 0 flat
};

// Facets of a mesh wall curved unlike the rest of it (keyword wall_facets:
// the blades' rounded ends): a contact there takes this radius in eq. 7.  The
// heat still counts to the wall; contacts name their group, 0 the wall's own.
struct FacetGroup {
  int wall;       // index into ThermalModel::walls
  double radius;  // signed radius of eq. 7 [m], as ThermalWall's
};

// near_contact: the largest cutoff gap over the smaller radius (beyond it the
// neighbour lists grow by (2 + cutoff)^3 / 8 and the lens carries little).
const double kNearCutoffMax = 1.0;

// A contact as the recording holds it (hearth_record.h), from the signed
// distance dist [m] of the two surfaces: overlapping (dist < 0), the elastic
// normal force k_n (-dist) [N] (conventions 3); apart, minus the gap.
inline double recorded_measure(double k_n, double dist) { return dist < 0.0 ? k_n * -dist : -dist; }

// Everything a thermal update needs besides the contacts.
struct ThermalModel {
  int nshells;
  double lambda_gas;        // [W/(m K)]
  double alpha_A;           // bed-wide heat-loss parameter [W/K] (eq. 12)
  double T_ambient;         // [K]
  bool use_solid, use_gas;  // parts of H = H_c + H_g that count (eq. 3)
  bool particle_particle;
  bool loss_exposed_only;  // alpha*A over the exposed particles only (heat_loss_share exposed)
  // near contacts (keyword near_contact): the cutoff gap over the smaller
  // radius of a pair (a wall: over the particle's radius); 0 off
  double near_cutoff;
  std::vector<Material> material;       // per atom type, index 1..ntypes
  std::vector<std::vector<double>> kn;  // normal stiffness per type pair [N/m]
  std::vector<ThermalWall> walls;
  std::vector<FacetGroup> facets;  // group g = 1.. is facets[g - 1]

  ThermalModel()
      : nshells(10),
        lambda_gas(0.0),
        alpha_A(0.0),
        T_ambient(0.0),
        use_solid(true),
        use_gas(true),
        particle_particle(true),
        loss_exposed_only(false),
        near_cutoff(0.0) {}

  // Eq. 7's signed radius of a contact with wall w in facet group `group`
  // (0: the wall's own).
  double contact_radius(int w, int group) const {
    return group > 0 ? facets[group - 1].radius : walls[w].radius;
  }

  // Eq. (3)-(11) for a particle of type ti, radius r [m] on wall w (facet
  // group `group`) pressed with the elastic normal force F_n [N]; zero for an
  // adiabatic wall.
  ContactConductance wall_contact(int ti, double r, int w, double F_n, int group = 0) const {
    ContactConductance h = {0.0, 0.0, 0.0, 0.0, 0.0};
    const ThermalWall &wall = walls[w];
    if (!wall.heated) return h;
    const Material &p = material[ti], &q = material[wall.type];
    h = contact_conductance(F_n, p.nu, effective_radius_wall(r, contact_radius(w, group)),
                            effective_modulus(p.E, q.E), harmonic_conductivity(p.lambda, q.lambda),
                            lambda_gas);
    return switched(h);
  }

  // Eq. (3)-(11) for two particles (types ti, tj, radii ri, rj [m]).  Eq. (5)
  // uses the particle's Poisson ratio; for two types the mean (1 - nu^2).
  ContactConductance pair_contact(int ti, int tj, double ri, double rj, double F_n) const {
    const Material &p = material[ti], &q = material[tj];
    const double one_minus_nu2 = 0.5 * ((1.0 - p.nu * p.nu) + (1.0 - q.nu * q.nu));
    const ContactConductance h = contact_conductance(
        F_n, std::sqrt(1.0 - one_minus_nu2), effective_radius(ri, rj), effective_modulus(p.E, q.E),
        harmonic_conductivity(p.lambda, q.lambda), lambda_gas);
    return switched(h);
  }

  // The cutoff gaps of near contacts [m] (0: off).
  double wall_near_cutoff(double r) const { return near_cutoff * r; }
  double pair_near_cutoff(double ri, double rj) const { return near_cutoff * std::min(ri, rj); }

  // A near contact's lens (hearth_heat_kernels.h, near_conductance) across the
  // gap s [m] to wall w, or between two particles; zero for an adiabatic wall
  // and beyond the cutoff.
  ContactConductance wall_near(double r, int w, double s, int group = 0) const {
    const ContactConductance none = {0.0, 0.0, 0.0, 0.0, 0.0};
    if (!walls[w].heated) return none;
    return lens(effective_radius_wall(r, contact_radius(w, group)), s, wall_near_cutoff(r));
  }
  ContactConductance pair_near(double ri, double rj, double s) const {
    return lens(effective_radius(ri, rj), s, pair_near_cutoff(ri, rj));
  }

  // A recorded contact's conductance from its measure (hearth_record.h):
  // >= 0 the elastic normal force F_n [N] of a touching contact, < 0 minus
  // the gap [m] of a near one.
  ContactConductance wall_recorded(int ti, double r, int w, double measure, int group = 0) const {
    return measure < 0.0 ? wall_near(r, w, -measure, group)
                         : wall_contact(ti, r, w, measure, group);
  }
  ContactConductance pair_recorded(int ti, int tj, double ri, double rj, double measure) const {
    return measure < 0.0 ? pair_near(ri, rj, -measure) : pair_contact(ti, tj, ri, rj, measure);
  }

  // Per-particle share of the bed-wide loss conductance (eq. 12).
  double loss_conductance(long n_particles) const {
    return alpha_A > 0.0 ? heat_loss_conductance(alpha_A, n_particles) : 0.0;
  }

  // The same with heat_loss_share exposed: a covered particle none, an
  // exposed one its share among the n_exposed (all of them if none is exposed).
  double loss_conductance(long n_particles, long n_exposed, bool covered) const {
    if (!loss_exposed_only) return loss_conductance(n_particles);
    if (n_exposed == 0) return loss_conductance(n_particles);
    return covered ? 0.0 : loss_conductance(n_exposed);
  }

 private:
  // near_conductance with its minimum gap l / r_eff, which depends on s_c /
  // r_eff only: solved once per ratio (a bed has a few kinds of contact) and
  // kept, not once per contact and update.
  ContactConductance lens(double r_eff, double s, double s_c) const {
    if (!(s < s_c) || s_c <= 0.0) return near_conductance(lambda_gas, r_eff, s, s_c, 0.0);
    const double c = s_c / r_eff;
    double e = -1.0;
    for (size_t k = 0; k < lens_gaps_.size(); k++)
      if (lens_gaps_[k].first == c) e = lens_gaps_[k].second;
    if (e < 0.0) {
      e = lens_minimum_gap(c);
      if (lens_gaps_.size() >= kLensGaps) lens_gaps_.erase(lens_gaps_.begin());
      lens_gaps_.push_back(std::make_pair(c, e));
    }
    return switched(near_conductance(lambda_gas, r_eff, s, s_c, e));
  }
  static const size_t kLensGaps = 32;
  mutable std::vector<std::pair<double, double>> lens_gaps_;  // (s_c / r_eff, l / r_eff)

  ContactConductance switched(ContactConductance h) const {
    if (!use_solid) h.solid = 0.0;
    if (!use_gas) h.gas = 0.0;
    return h;
  }
};

// Cumulative energy ledger [J].  flat(): walls 0..M-1, then the slots below.
struct EnergyLedger {
  // CHARGED / GONE: heat content of the particles that joined / left the
  // group, relative to the reference temperature; N_*: their number.
  // WALL_NEAR / PP_NEAR_GROSS: the parts of WALL_GAS and PP_GROSS that
  // crossed near contacts (near_contact).  Old restarts hold the slots before
  // CHARGED (BATCH_SLOTS, layout 1) or before WALL_NEAR (TURNOVER_SLOTS,
  // layouts 2 and 3).
  enum Slot {
    WALL_SOLID,
    WALL_GAS,
    LOSS,
    PP_NET,
    STORED,
    PP_GROSS,
    CHARGED,
    GONE,
    N_CHARGED,
    N_GONE,
    WALL_NEAR,
    PP_NEAR_GROSS,
    SLOTS,
    BATCH_SLOTS = CHARGED,
    TURNOVER_SLOTS = WALL_NEAR
  };
  std::vector<double> wall;  // energy in from each wall
  double slot[SLOTS];

  explicit EnergyLedger(int nwall = 0) : wall(nwall, 0.0) {
    for (int k = 0; k < SLOTS; k++) slot[k] = 0.0;
  }
  std::vector<double> flat() const {
    std::vector<double> v(wall);
    v.insert(v.end(), slot, slot + SLOTS);
    return v;
  }
  // From flat(): the walls, then the first `nslots` slots (the rest 0).
  void assign(const double *flat_values, int nwall, int nslots = SLOTS) {
    wall.assign(flat_values, flat_values + nwall);
    for (int k = 0; k < SLOTS; k++) slot[k] = k < nslots ? flat_values[nwall + k] : 0.0;
  }
  static int size(int nwall) { return nwall + SLOTS; }
  // The part a recording's state holds: a recording has a fixed set of particles.
  static int batch_size(int nwall) { return nwall + BATCH_SLOTS; }
};

// Particle-particle flows of one thermal update [W] and contact counts, per
// particle (local index), accumulated pair by pair with add_pair_flow.
struct PairFlows {
  std::vector<double> solid, gas;
  std::vector<int> count;
  void reset(size_t n) {
    solid.assign(n, 0.0);
    gas.assign(n, 0.0);
    count.assign(n, 0);
  }
};

// One pair in contact with conductance h, explicit in both surface
// temperatures (T_i, T_j) so that the pair flux is antisymmetric and an
// isolated group conserves energy: adds to particle i and, when `both`, to
// particle j (j's owner adds it otherwise).  Returns |H dT| [W], the pair's
// gross exchange rate.
inline double add_pair_flow(const ContactConductance &h, double T_i, double T_j, size_t i, size_t j,
                            bool both, PairFlows &f) {
  const double dT = T_j - T_i;
  f.solid[i] += h.solid * dT;
  f.gas[i] += h.gas * dT;
  f.count[i]++;
  if (both) {
    f.solid[j] -= h.solid * dT;
    f.gas[j] -= h.gas * dT;
    f.count[j]++;
  }
  return std::fabs(h.total() * dT);
}

// Heat capacities C[k] [J/K] of a particle's shells and the conductances
// G[k] [W/K] between shells k and k+1 (hearth_heat_kernels.h), and their
// elimination factors for the step dt (shell_factor), kept while dt stays.
struct ShellProperties {
  std::vector<double> C, G, c_prime, inv_denom, c_dt;
  double factored_dt;
  ShellProperties() : factored_dt(-1.0) {}
};

inline void shell_properties(const ThermalModel &m, int ti, double radius, double mass,
                             ShellProperties &p) {
  const int n = m.nshells;
  const Material &mat = m.material[ti];
  const double C_total = mass * mat.cp;
  p.C.resize(n);
  p.G.resize(n > 1 ? n - 1 : 1);
  for (int k = 0; k < n; k++) p.C[k] = C_total * shell_volume_fraction(k, n);
  for (int k = 0; k < n - 1; k++) p.G[k] = shell_conductance(k, n, radius, mat.lambda);
  p.c_prime.resize(n);
  p.inv_denom.resize(n);
  p.c_dt.resize(n);
  p.factored_dt = -1.0;
}

// One backward-Euler step of particle shells T[0..n-1] over dt [s] with
// shell properties `shell`, per-wall conductances g_solid/g_gas [W/K]
// (implicit in the surface temperature), the explicit particle-particle
// flows q_pp_solid/q_pp_gas [W] and the per-particle loss conductance g_loss
// [W/K].  Writes the particle's flows (flow_columns) to row and books the
// delivered heat, evaluated with the new surface temperature, so the ledger
// closes to round-off.  work: n doubles.
inline void particle_update(const ThermalModel &m, double dt, ShellProperties &shell,
                            const double *g_solid, const double *g_gas, double q_pp_solid,
                            double q_pp_gas, double g_loss, int n_wall_contacts, int n_pp_contacts,
                            double *T, double *row, EnergyLedger &ledger, double *work) {
  const int n = m.nshells;
  const int nwall = static_cast<int>(m.walls.size());
  double G_ext = g_loss, S = g_loss * m.T_ambient;
  for (int w = 0; w < nwall; w++) {
    const double g = g_solid[w] + g_gas[w];
    G_ext += g;
    S += g * m.walls[w].temperature;
  }
  const double Q_expl = q_pp_solid + q_pp_gas;
  const double *C = shell.C.data();
  if (shell.factored_dt != dt) {
    shell_factor(n, dt, C, shell.G.data(), shell.c_prime.data(), shell.inv_denom.data(),
                 shell.c_dt.data());
    shell.factored_dt = dt;
  }
  double E_old = 0.0;
  for (int k = 0; k < n; k++) E_old += C[k] * T[k];
  shell_solve(n, shell.c_dt.data(), shell.G.data(), shell.c_prime.data(), shell.inv_denom.data(),
              G_ext, S, Q_expl, T, work);
  double E_new = 0.0;
  for (int k = 0; k < n; k++) E_new += C[k] * T[k];

  const double Ts = T[n - 1];
  double in_solid = 0.0, in_gas = 0.0;
  for (int w = 0; w < nwall; w++) {
    const double dTw = m.walls[w].temperature - Ts;
    const double qs = g_solid[w] * dTw, qg = g_gas[w] * dTw;
    row[2 * w] = qs;
    row[2 * w + 1] = qg;
    ledger.wall[w] += (qs + qg) * dt;
    in_solid += qs;
    in_gas += qg;
  }
  ledger.slot[EnergyLedger::WALL_SOLID] += in_solid * dt;
  ledger.slot[EnergyLedger::WALL_GAS] += in_gas * dt;
  const double q_loss = g_loss * (Ts - m.T_ambient);
  row[flow_column(nwall, FLOW_PP_SOLID)] = q_pp_solid;
  row[flow_column(nwall, FLOW_PP_GAS)] = q_pp_gas;
  row[flow_column(nwall, FLOW_LOSS)] = q_loss;
  row[flow_column(nwall, FLOW_WALL_CONTACTS)] = n_wall_contacts;
  row[flow_column(nwall, FLOW_PAIR_CONTACTS)] = n_pp_contacts;
  ledger.slot[EnergyLedger::LOSS] += q_loss * dt;
  ledger.slot[EnergyLedger::PP_NET] += Q_expl * dt;
  ledger.slot[EnergyLedger::STORED] += E_new - E_old;
}

// Scratch space of the convenience form below (reused to avoid allocation):
// the shell properties of the last particle, kept while the next has the same
// type, radius and mass (a bed of equal spheres factors once per dt).
struct ShellScratch {
  ShellProperties shell;
  std::vector<double> work;
  int type;
  double radius, mass;
  ShellScratch() : type(-1), radius(0.0), mass(0.0) {}
};

// The same step for a particle of type ti, radius [m] and mass [kg], its
// shell properties computed on the spot.
inline void particle_update(const ThermalModel &m, double dt, int ti, double radius, double mass,
                            const double *g_solid, const double *g_gas, double q_pp_solid,
                            double q_pp_gas, double g_loss, int n_wall_contacts, int n_pp_contacts,
                            double *T, double *row, EnergyLedger &ledger, ShellScratch &s) {
  if (ti != s.type || radius != s.radius || mass != s.mass ||
      static_cast<int>(s.shell.C.size()) != m.nshells) {
    shell_properties(m, ti, radius, mass, s.shell);
    s.type = ti;
    s.radius = radius;
    s.mass = mass;
  }
  s.work.resize(m.nshells);
  particle_update(m, dt, s.shell, g_solid, g_gas, q_pp_solid, q_pp_gas, g_loss, n_wall_contacts,
                  n_pp_contacts, T, row, ledger, s.work.data());
}

// Closure error of a ledger: stored - (walls - loss + pp net + charged -
// gone) [J].
inline double ledger_closure(const EnergyLedger &L) {
  typedef EnergyLedger E;
  double walls = 0.0;
  for (size_t w = 0; w < L.wall.size(); w++) walls += L.wall[w];
  return L.slot[E::STORED] -
         (walls - L.slot[E::LOSS] + L.slot[E::PP_NET] + L.slot[E::CHARGED] - L.slot[E::GONE]);
}

// Heat content of a particle's shells relative to T_ref [J]: sum over k of
// C_k (T_k - T_ref), C_k = m c_p times the shell's volume fraction.
inline double shell_heat_content(int n, double mass, double cp, const double *T, double T_ref) {
  double E = 0.0;
  for (int k = 0; k < n; k++) E += shell_volume_fraction(k, n) * (T[k] - T_ref);
  return mass * cp * E;
}

// Volume-mean temperature of a particle's shells [K].
inline double shell_mean_temperature(int n, const double *T) {
  double sum = 0.0;
  for (int k = 0; k < n; k++) sum += shell_volume_fraction(k, n) * T[k];
  return sum;
}

// One LedgerColumn (hearth_outputs.def) of a (global) ledger.
inline double ledger_value(const EnergyLedger &L, int column) {
  typedef EnergyLedger E;
  switch (column) {
    case LEDGER_WALLS_SOLID:
      return L.slot[E::WALL_SOLID];
    case LEDGER_WALLS_GAS:
      return L.slot[E::WALL_GAS];
    case LEDGER_LOSS:
      return L.slot[E::LOSS];
    case LEDGER_PP_NET:
      return L.slot[E::PP_NET];
    case LEDGER_STORED:
      return L.slot[E::STORED];
    case LEDGER_CLOSURE:
      return ledger_closure(L);
    case LEDGER_PP_GROSS:
      return L.slot[E::PP_GROSS];
    case LEDGER_CHARGED:
      return L.slot[E::CHARGED];
    case LEDGER_GONE:
      return L.slot[E::GONE];
    case LEDGER_N_CHARGED:
      return L.slot[E::N_CHARGED];
    case LEDGER_N_GONE:
      return L.slot[E::N_GONE];
    case LEDGER_WALLS_NEAR:
      return L.slot[E::WALL_NEAR];
    case LEDGER_PP_NEAR_GROSS:
      return L.slot[E::PP_NEAR_GROSS];
  }
  return 0.0;
}

// The ledger part of the global vector: per wall, then every LedgerColumn.
inline std::vector<double> ledger_values(const EnergyLedger &L) {
  std::vector<double> v(L.wall);
  for (int c = 0; c < LEDGER_COLUMNS; c++) v.push_back(ledger_value(L, c));
  return v;
}

}  // namespace hearth

#endif
