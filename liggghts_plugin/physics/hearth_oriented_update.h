// One thermal update of an orientation-resolved particle (a contact heats the
// side it touches, not the whole surface shell), shared
// by fix heat/shells (coupled) and hearth-replay (recorded contacts), as
// particle_update of hearth_thermal_step.h is for the radial model: the
// contacts' heat into the surface cells (the solid part into the cell under the
// contact, the gas layer's over its footprint, hearth_footprint.h), the pair flows per cell,
// the loss spread evenly over the surface cells, the conduction inside when
// it is due (hearth_oriented.h), the ledger booked from each source's exact
// heat, the shell means for the outputs.
#ifndef HEARTH_ORIENTED_UPDATE_H
#define HEARTH_ORIENTED_UPDATE_H

#include <cmath>
#include <vector>

#include "hearth_footprint.h"
#include "hearth_oriented.h"
#include "hearth_thermal_step.h"

namespace hearth {

// One wall contact of a particle: the surface cell under it (where the solid
// part enters), the wall, its conductance parts [W/K], and where its gas
// part's footprint shares start in the update's list (n_c per contact,
// hearth_footprint.h).
struct CellContact {
  int cell, wall;
  double solid, gas;
  size_t shares;
};

// The surface cell under the contact in the space-frame direction u (from
// the particle's centre towards the contact) of a particle with orientation q.
inline int contact_cell_of(const SphereCells &cells, const double *q, const double *u) {
  double body[3];
  space_to_body(q, u, body);
  return cells.cell_of(body[0], body[1], body[2]);
}

// One pair in contact: the solid part H_c between the cells under the
// contact, surface cell ci of particle i and cj of particle j; the gas part
// H_g over each side's footprint (hearth_footprint.h: wi, wj, n_c shares
// each, summing to 1), each cell of a side driven by its own temperature
// against the other side's footprint mean T_bar = sum w T: into cell c of i
// wi[c] H_g (T_bar_j - T_i,c), so that i's total is H_g (T_bar_j - T_bar_i)
// and j's its opposite.  Explicit in both particles' temperatures (Ti, Tj:
// their surface cells), as add_pair_flow is for the radial model: adds into
// i's cells and totals and, when `both`, into j's (j's owner adds it
// otherwise).  cell_solid/cell_gas: per particle and cell [W].  Returns the
// pair's gross exchange rate |H_c dT + H_g (T_bar_j - T_bar_i)| [W].
inline double add_cell_pair_flow(const ContactConductance &h, const double *Ti, const double *Tj,
                                 const double *wi, const double *wj, size_t i, int ci, size_t j,
                                 int cj, bool both, int n_c, double *cell_solid, double *cell_gas,
                                 PairFlows &f) {
  const double dT = Tj[cj] - Ti[ci];
  double mean_i = 0.0, mean_j = 0.0;
  if (h.gas != 0.0)
    for (int c = 0; c < n_c; c++) {
      mean_i += wi[c] * Ti[c];
      mean_j += wj[c] * Tj[c];
    }
  const double dT_gas = mean_j - mean_i;
  cell_solid[i * n_c + ci] += h.solid * dT;
  f.solid[i] += h.solid * dT;
  f.gas[i] += h.gas * dT_gas;
  f.count[i]++;
  if (h.gas != 0.0)
    for (int c = 0; c < n_c; c++) cell_gas[i * n_c + c] += wi[c] * h.gas * (mean_j - Ti[c]);
  if (both) {
    cell_solid[j * n_c + cj] -= h.solid * dT;
    f.solid[j] -= h.solid * dT;
    f.gas[j] -= h.gas * dT_gas;
    f.count[j]++;
    if (h.gas != 0.0)
      for (int c = 0; c < n_c; c++) cell_gas[j * n_c + c] += wj[c] * h.gas * (mean_i - Tj[c]);
  }
  return std::fabs(h.solid * dT + h.gas * dT_gas);
}

// The time to conduct over at step `now` [s], 0 if the conduction is not due
// yet: due once `interval` steps have passed since `last`, which then moves
// to now (fix heat/shells cell_every, the replay's recorded interval).
inline double conduction_due(long long now, long long &last, long long interval, double timestep) {
  if (now - last < interval) return 0.0;
  const double dt = static_cast<double>(now - last) * timestep;
  last = now;
  return dt;
}

// Scratch of cells_particle_update, reused between particles.
struct CellScratch {
  SurfaceSources src;
  std::vector<double> work, T_dt, scale;
};

// The update of one particle over dt [s] with node temperatures T
// (p.nodes()) and conduction over conduct_dt [s] (0: not this update).
// contacts: its wall contacts, shares: their gas footprints (n_c per
// contact, at CellContact::shares); pp_solid/pp_gas: the pair flows into each
// surface cell [W] (p.n_c each), pp totals and counts for the flow row;
// g_loss: the particle's loss conductance [W/K].  Writes the shell means
// (n_r) to shells and the flows (flow_columns) to row; books the ledger.
inline void cells_particle_update(const ThermalModel &m, const OrientedProperties &p, double dt,
                                  double conduct_dt, const std::vector<CellContact> &contacts,
                                  const double *shares, const double *pp_solid,
                                  const double *pp_gas, double pp_solid_total, double pp_gas_total,
                                  int n_pair_contacts, double g_loss, double *T, double *shells,
                                  double *row, EnergyLedger &ledger, CellScratch &s) {
  typedef EnergyLedger E;
  const int N = p.n_c, n = p.n_r;
  const int nwall = static_cast<int>(m.walls.size());
  s.src.reset(N);
  s.T_dt.assign(N, 0.0);
  s.work.resize(p.nodes());
  for (size_t k = 0; k < contacts.size(); k++) {
    const CellContact &c = contacts[k];
    const double Tw = m.walls[c.wall].temperature;
    s.src.g[c.cell] += c.solid;
    s.src.s[c.cell] += c.solid * Tw;
    if (c.gas == 0.0) continue;
    const double *w = shares + c.shares;
    for (int j = 0; j < N; j++) {
      const double g = c.gas * w[j];
      s.src.g[j] += g;
      s.src.s[j] += g * Tw;
    }
  }
  const double g_loss_cell = g_loss / N;
  for (int c = 0; c < N; c++) {
    s.src.g[c] += g_loss_cell;
    s.src.s[c] += g_loss_cell * m.T_ambient;
    s.src.q[c] = pp_solid[c] + pp_gas[c];
  }
  // each cell's implicit sources in series with the half cell from the surface to
  // its node (R_half): every source of the cell scaled by 1 / (1 + G R_half),
  // G the cell's total; the surface temperature T_s = T + flux R_half
  s.scale.resize(N);
  for (int c = 0; c < N; c++) {
    s.scale[c] = 1.0 / (1.0 + s.src.g[c] * p.R_half);
    s.src.g[c] *= s.scale[c];
    s.src.s[c] *= s.scale[c];
  }
  // the stored heat before and after, over the nodes the step changes
  const double E_old = conduct_dt > 0.0 ? oriented_energy(p, T) : surface_energy(p, T);
  oriented_source_step(p, s.src, dt, T, s.T_dt.data());
  if (conduct_dt > 0.0) oriented_conduct(p, conduct_dt, T, s.work.data());
  const double E_new = conduct_dt > 0.0 ? oriented_energy(p, T) : surface_energy(p, T);

  // what each source delivered, exactly (its conductance is fixed over the step)
  for (int w = 0; w < 2 * nwall; w++) row[w] = 0.0;
  for (size_t k = 0; k < contacts.size(); k++) {
    const CellContact &c = contacts[k];
    const double Tw_dt = m.walls[c.wall].temperature * dt;
    const double solid = c.solid * s.scale[c.cell] * (Tw_dt - s.T_dt[c.cell]);  // [J]
    double gas = 0.0;
    if (c.gas != 0.0) {
      const double *w = shares + c.shares;
      for (int j = 0; j < N; j++) gas += w[j] * s.scale[j] * (Tw_dt - s.T_dt[j]);
      gas *= c.gas;
    }
    ledger.wall[c.wall] += solid + gas;
    ledger.slot[E::WALL_SOLID] += solid;
    ledger.slot[E::WALL_GAS] += gas;
    row[2 * c.wall] += solid / dt;
    row[2 * c.wall + 1] += gas / dt;
  }
  double loss = 0.0, pp = 0.0;
  for (int c = 0; c < N; c++) {
    loss += g_loss_cell * s.scale[c] * (s.T_dt[c] - m.T_ambient * dt);
    pp += s.src.q[c] * dt;
  }
  ledger.slot[E::LOSS] += loss;
  ledger.slot[E::PP_NET] += pp;
  ledger.slot[E::STORED] += E_new - E_old;
  row[flow_column(nwall, FLOW_PP_SOLID)] = pp_solid_total;
  row[flow_column(nwall, FLOW_PP_GAS)] = pp_gas_total;
  row[flow_column(nwall, FLOW_LOSS)] = loss / dt;
  row[flow_column(nwall, FLOW_WALL_CONTACTS)] = static_cast<double>(contacts.size());
  row[flow_column(nwall, FLOW_PAIR_CONTACTS)] = n_pair_contacts;
  // the shell means (the outputs); between conduction steps only the surface's change
  for (int k = conduct_dt > 0.0 ? 0 : n - 1; k < n; k++) shells[k] = shell_mean(p, T, k);
}

}  // namespace hearth

#endif
