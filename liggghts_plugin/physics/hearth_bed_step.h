// One thermal update of the whole bed, shared by fix heat/shells (contacts
// from the LIGGGHTS mechanics) and hearth-replay (contacts from a
// recording): the particle pairs' explicit flows, then every particle's step
// with its wall contacts, the energy ledger and the contact statistics.  The
// particle model (radial shells or orientation-resolved cells) is a
// ParticleStep; the callers only list the contacts.  No LIGGGHTS types here.
#ifndef HEARTH_BED_STEP_H
#define HEARTH_BED_STEP_H

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "hearth_footprint.h"
#include "hearth_oriented_update.h"
#include "hearth_sphere_cells.h"
#include "hearth_thermal_step.h"

namespace hearth {

// A particle as the bed step reads and writes it: its kind and views into
// the caller's storage.  shells: n_r temperatures (with cells the shell
// means); nodes, q: with cells the node temperatures and the orientation
// quaternion (body to space); row: its flow columns (local particles only).
struct BedParticle {
  int type;
  double radius, mass;
  double *shells, *nodes, *q, *row;
};

// A pair in contact: particles i and j (indices into the bed's particles),
// `both` false when j's owner adds j's side itself (a ghost partner), its
// conductance, and the direction from i towards j in space (any length).
struct BedPair {
  int i, j;
  bool both;
  ContactConductance h;
  double u[3];
};

// A wall contact of particle i: the wall, its conductance and the direction
// from the particle's centre towards the contact point in space (any length).
struct BedWallContact {
  int i, wall;
  ContactConductance h;
  double u[3];
  int group;  // facet group of the wall (ThermalModel::facets), 0: the wall's own curvature
};

// A model's properties per particle kind (type, radius, mass), made once per
// kind and kept: a bed holds a few kinds.  get(p, fresh, make): the kind's
// properties, made by make(props) when the kind is new or fresh(props) fails.
template <class Props>
class KindCache {
 public:
  template <class Fresh, class Make>
  Props &get(const BedParticle &p, Fresh fresh, Make make) {
    for (size_t k = 0; k < kinds_.size(); k++)
      if (kinds_[k].type == p.type && kinds_[k].radius == p.radius && kinds_[k].mass == p.mass &&
          fresh(kinds_[k].props))
        return kinds_[k].props;
    if (kinds_.size() >= kMaxKinds) kinds_.pop_back();
    Kind k;
    k.type = p.type;
    k.radius = p.radius;
    k.mass = p.mass;
    kinds_.push_back(k);
    make(kinds_.back().props);
    return kinds_.back().props;
  }

 private:
  struct Kind {
    int type;
    double radius, mass;
    Props props;
  };
  static const size_t kMaxKinds = 64;
  std::vector<Kind> kinds_;
};

// One particle model's part of the bed step.
class ParticleStep {
 public:
  explicit ParticleStep(const ThermalModel &m) : m_(&m) {}
  virtual ~ParticleStep() {}
  // Starts an update of nlocal particles at time step `step` (of `timestep` s).
  virtual void begin(size_t nlocal, long long step, double timestep) = 0;
  // The explicit flow of pair p into a's and (both) b's sources; returns |H dT| [W].
  virtual double pair_flow(const BedPair &p, const BedParticle &a, const BedParticle &b) = 0;
  // Particle i's step over dt [s] with its nc wall contacts c, their sums per
  // wall g_solid/g_gas [W/K] and its loss conductance g_loss [W/K].
  virtual void particle_step(size_t i, const BedParticle &p, double dt, const BedWallContact *c,
                             size_t nc, const double *g_solid, const double *g_gas, double g_loss,
                             EnergyLedger &ledger) = 0;
  // Heat content of the particle relative to T_ref [J].
  virtual double heat_content(const BedParticle &p, double T_ref) = 0;
  PairFlows flows;  // of this update, per local particle

 protected:
  const ThermalModel *m_;
};

// The radial model: n_r shells, all contact heat through the surface shell
// (particle_update of hearth_thermal_step.h).
class RadialStep : public ParticleStep {
 public:
  explicit RadialStep(const ThermalModel &m) : ParticleStep(m) {}
  void begin(size_t nlocal, long long, double) { flows.reset(nlocal); }
  double pair_flow(const BedPair &p, const BedParticle &a, const BedParticle &b) {
    const int n = m_->nshells;
    return add_pair_flow(p.h, a.shells[n - 1], b.shells[n - 1], p.i, p.j, p.both, flows);
  }
  void particle_step(size_t i, const BedParticle &p, double dt, const BedWallContact *, size_t nc,
                     const double *g_solid, const double *g_gas, double g_loss,
                     EnergyLedger &ledger) {
    ShellProperties &shell = properties(p);
    work_.resize(m_->nshells);
    particle_update(*m_, dt, shell, g_solid, g_gas, flows.solid[i], flows.gas[i], g_loss,
                    static_cast<int>(nc), flows.count[i], p.shells, p.row, ledger, work_.data());
  }
  double heat_content(const BedParticle &p, double T_ref) {
    return shell_heat_content(m_->nshells, p.mass, m_->material[p.type].cp, p.shells, T_ref);
  }

 private:
  // The shell properties of p's kind (made again if the shell count changed).
  ShellProperties &properties(const BedParticle &p) {
    const ThermalModel &m = *m_;
    return kinds_.get(
        p, [&m](const ShellProperties &s) { return static_cast<int>(s.C.size()) == m.nshells; },
        [&m, &p](ShellProperties &s) { shell_properties(m, p.type, p.radius, p.mass, s); });
  }
  KindCache<ShellProperties> kinds_;
  std::vector<double> work_;
};

// Orientation-resolved particles: each of the outer n_cs shells in n_c
// cells fixed in the body frame (hearth_oriented.h), the contacts' heat into
// the surface cells under them, the conduction inside every `interval`
// steps (cells_particle_update of hearth_oriented_update.h).
class CellStep : public ParticleStep {
 public:
  CellStep(const ThermalModel &m, int n_c, int n_cs)
      : ParticleStep(m),
        interval(0),
        last_conduct(0),
        cells_(new SphereCells(n_c)),
        footprint_(new Footprint(*cells_)),
        n_c_(n_c),
        n_cs_(n_cs),
        conduct_dt_(0.0) {}
  // node temperatures per particle, and the first surface cell among them
  int nodes() const { return (m_->nshells - n_cs_) + n_cs_ * n_c_; }
  int surface() const { return (m_->nshells - n_cs_) + (n_cs_ - 1) * n_c_; }
  int cells() const { return n_c_; }
  int cell_shells() const { return n_cs_; }
  const SphereCells &geometry() const { return *cells_; }

  void begin(size_t nlocal, long long step, double timestep) {
    flows.reset(nlocal);
    // zero only the rows the last update's pairs wrote: most particles touch
    // no other, and the whole table is n_c doubles per particle twice
    if (cell_pp_solid_.size() != nlocal * n_c_) {
      cell_pp_solid_.assign(nlocal * n_c_, 0.0);
      cell_pp_gas_.assign(nlocal * n_c_, 0.0);
    } else {
      for (size_t k = 0; k < pp_rows_.size(); k++) {
        const size_t first = pp_rows_[k] * n_c_;
        std::fill(&cell_pp_solid_[first], &cell_pp_solid_[first] + n_c_, 0.0);
        std::fill(&cell_pp_gas_[first], &cell_pp_gas_[first] + n_c_, 0.0);
      }
    }
    pp_rows_.clear();
    conduct_dt_ = conduction_due(step, last_conduct, interval, timestep);
  }
  // each side's surface cell under the contact point and its gas footprint,
  // from its own body frame (the partner's curvature r_i / r_j)
  double pair_flow(const BedPair &p, const BedParticle &a, const BedParticle &b) {
    const double v[3] = {-p.u[0], -p.u[1], -p.u[2]};
    const int ci = contact_cell_of(*cells_, a.q, p.u), cj = contact_cell_of(*cells_, b.q, v);
    const int s = surface();
    pp_rows_.push_back(p.i);
    if (p.both) pp_rows_.push_back(p.j);
    share_a_.resize(n_c_);
    share_b_.resize(n_c_);
    if (p.h.gas != 0.0) {
      shares(a.q, p.u, p.h, a.radius, a.radius / b.radius, share_a_.data());
      shares(b.q, v, p.h, b.radius, b.radius / a.radius, share_b_.data());
    }
    return add_cell_pair_flow(p.h, a.nodes + s, b.nodes + s, share_a_.data(), share_b_.data(), p.i,
                              ci, p.j, cj, p.both, n_c_, cell_pp_solid_.data(), cell_pp_gas_.data(),
                              flows);
  }
  // The gas footprint's shares (n_c) of contact h in the space direction u
  // on a particle of radius r [m] with orientation q: sin theta_c = a_c / r,
  // kappa = r / R_partner, a near contact's lens offsets over r.
  void shares(const double *q, const double *u, const ContactConductance &h, double r, double kappa,
              double *w) {
    double body[3];
    space_to_body(q, u, body);
    const double n = std::sqrt(body[0] * body[0] + body[1] * body[1] + body[2] * body[2]);
    for (int d = 0; d < 3; d++) body[d] /= n;
    if (!h.near()) {
      footprint_->touching_weights(body, h.a_c / r, kappa, w);
      return;
    }
    const LensGap gap = {h.gap_inner / r, h.gap_outer / r};
    footprint_->weights(body, h.a_c / r, kappa, w, gap);
  }
  void particle_step(size_t i, const BedParticle &p, double dt, const BedWallContact *c, size_t nc,
                     const double *, const double *, double g_loss, EnergyLedger &ledger) {
    const OrientedProperties &props = properties(p);
    contacts_.clear();
    wall_shares_.clear();
    for (size_t k = 0; k < nc; k++) {
      const CellContact cc = {contact_cell_of(*cells_, p.q, c[k].u), c[k].wall, c[k].h.solid,
                              c[k].h.gas, wall_shares_.size()};
      contacts_.push_back(cc);
      if (c[k].h.gas == 0.0) continue;
      wall_shares_.resize(wall_shares_.size() + n_c_);
      // the wall's curvature (eq. 7's signed radius, 0 flat): kappa = r / R_w
      const double R_w = m_->contact_radius(c[k].wall, c[k].group);
      shares(p.q, c[k].u, c[k].h, p.radius, R_w == 0.0 ? 0.0 : p.radius / R_w,
             &wall_shares_[cc.shares]);
    }
    cells_particle_update(*m_, props, dt, conduct_dt_, contacts_, wall_shares_.data(),
                          &cell_pp_solid_[i * n_c_], &cell_pp_gas_[i * n_c_], flows.solid[i],
                          flows.gas[i], flows.count[i], g_loss, p.nodes, p.shells, p.row, ledger,
                          scratch_);
  }
  double heat_content(const BedParticle &p, double T_ref) {
    return oriented_energy(properties(p), p.nodes) - p.mass * m_->material[p.type].cp * T_ref;
  }

  long long interval;      // steps between the conduction steps inside the particles
  long long last_conduct;  // time step of the last conduction step

 private:
  // The conduction network of p's kind.
  const OrientedProperties &properties(const BedParticle &p) {
    return kinds_.get(
        p, [](const OrientedProperties &) { return true; },
        [this, &p](OrientedProperties &props) {
          const Material &mat = m_->material[p.type];
          oriented_properties(*cells_, m_->nshells, n_cs_, p.radius, p.mass, mat.cp, mat.lambda,
                              props);
        });
  }
  std::unique_ptr<SphereCells> cells_;
  std::unique_ptr<Footprint> footprint_;
  int n_c_, n_cs_;
  double conduct_dt_;  // of this update [s] (0: no conduction step)
  KindCache<OrientedProperties> kinds_;
  std::vector<CellContact> contacts_;
  std::vector<double> cell_pp_solid_, cell_pp_gas_;      // per local particle and cell [W]
  std::vector<size_t> pp_rows_;                          // ... the rows written since begin()
  std::vector<double> wall_shares_, share_a_, share_b_;  // gas footprints (n_c per contact)
  CellScratch scratch_;
};

// The contacts of one update: the pairs in the order their flows are added,
// the wall contacts grouped by particle in the order of `members`.
struct BedContacts {
  std::vector<BedPair> pairs;
  std::vector<BedWallContact> walls;
  void clear() {
    pairs.clear();
    walls.clear();
  }
};

// One thermal update over dt [s] of the particles `members` (indices into
// `particles`, which also holds every pair partner): the pair flows (with
// particle_particle on), then each member's step with its wall contacts and
// loss conductance loss_share[i].  Adds the gross pair exchange to the
// ledger and the contact statistics (hearth_outputs.def) to `stats`; returns
// how many wall contacts belonged to the members in order (the caller checks
// that it is all of them).  g: scratch.
inline size_t bed_step(const ThermalModel &m, ParticleStep &model, double dt,
                       const std::vector<BedParticle> &particles, const std::vector<int> &members,
                       const BedContacts &contacts, const std::vector<double> &loss_share,
                       EnergyLedger &ledger, double *stats, std::vector<double> &g) {
  double gross = 0.0, near_gross = 0.0;
  if (m.particle_particle)
    for (size_t k = 0; k < contacts.pairs.size(); k++) {
      const BedPair &p = contacts.pairs[k];
      const double q = model.pair_flow(p, particles[p.i], particles[p.j]);
      const double share = p.both ? 1.0 : 0.5;  // a ghost pair is seen twice
      stats[STAT_PAIR_CONDUCTANCE] += share * p.h.total();
      stats[p.h.near() ? STAT_NEAR_PAIRS : STAT_PAIR_CONTACTS] += share;
      const double gk = share * q * dt;
      gross += gk;
      if (p.h.near()) near_gross += gk;
    }
  ledger.slot[EnergyLedger::PP_GROSS] += gross;
  ledger.slot[EnergyLedger::PP_NEAR_GROSS] += near_gross;

  const int nwall = static_cast<int>(m.walls.size());
  g.assign(4 * nwall, 0.0);
  double *g_solid = g.data(), *g_gas = g.data() + nwall, *g_near = g.data() + 2 * nwall;
  double *wall_before = g.data() + 3 * nwall;
  const std::vector<BedWallContact> &walls = contacts.walls;
  size_t e = 0;
  for (size_t k = 0; k < members.size(); k++) {
    const int i = members[k];
    for (int w = 0; w < nwall; w++) g_solid[w] = g_gas[w] = g_near[w] = 0.0;
    const size_t first = e;
    size_t n_near = 0;
    for (; e < walls.size() && walls[e].i == i; e++) {
      g_solid[walls[e].wall] += walls[e].h.solid;
      g_gas[walls[e].wall] += walls[e].h.gas;
      if (!walls[e].h.near()) continue;
      g_near[walls[e].wall] += walls[e].h.gas;
      n_near++;
    }
    for (int w = 0; w < nwall; w++) stats[STAT_WALL_CONDUCTANCE] += g_solid[w] + g_gas[w];
    stats[STAT_WALL_CONTACTS] += static_cast<double>(e - first - n_near);
    stats[STAT_NEAR_WALL_CONTACTS] += static_cast<double>(n_near);
    if (n_near > 0) std::copy(ledger.wall.begin(), ledger.wall.end(), wall_before);
    model.particle_step(i, particles[i], dt, walls.data() + first, e - first, g_solid, g_gas,
                        loss_share[i], ledger);
    // the near contacts' part of each wall's heat, by their share of its
    // conductance (exact for the radial model: one surface temperature
    // drives all contacts of a wall)
    if (n_near > 0)
      for (int w = 0; w < nwall; w++)
        if (g_near[w] > 0.0)
          ledger.slot[EnergyLedger::WALL_NEAR] +=
              (ledger.wall[w] - wall_before[w]) * g_near[w] / (g_solid[w] + g_gas[w]);
  }
  return e;
}

}  // namespace hearth

#endif
