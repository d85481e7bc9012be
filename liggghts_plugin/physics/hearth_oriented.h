// Orientation-resolved particles (a contact heats the side it touches): each particle's shells
// split into the equal-area cells of hearth_sphere_cells.h, fixed in the body frame, turned with
// the particle by a quaternion integrated from its angular velocity.  Conduction radially (within a
// cell's column) and tangentially (between neighbouring cells of a shell); contact heat enters the
// surface cell under the contact point.  Stateless functions on plain arrays, shared by fix
// heat/shells and hearth-replay.
//
// Discretisation: shell k (equal thickness dr = R/n_r, mid radius m_k) of
// cell c holds C_k / n_c (C_k the shell's heat capacity, as in the radial
// model); between shells k and k+1 of one cell G_k / n_c (the radial model's
// spherical-shell conductance, shared equally); between neighbouring cells
// a, b of shell k, a two-point flux through the face of area
// dr m_k e_ab at the centroid distance m_k d_ab: lambda dr e_ab / d_ab.
// With all cells of a shell equal this is the radial model exactly.
//
// Time stepping, split (Lie): the sources act on the surface cells alone,
// each cell by backward Euler over the thermal step (unconditionally stable,
// and what it books is exactly what it added); the conduction inside the
// particle then runs explicitly (forward Euler) in sub-steps no longer than
// kStabilityMargin times its stability limit min_i C_i / sum_j G_ij
// (Gershgorin bound of the internal conduction matrix). The conduction may
// run less often than the sources, over the time since it last ran (fix
// heat/shells `cell_every`): the time it lags is small against the surface
// cell's own conduction time (C / G, about 10 s for POM at 48 cells). Pair
// fluxes are antisymmetric: the heat inside a particle is conserved to
// round-off, and each source step books what enters through the boundary.
#ifndef HEARTH_ORIENTED_H
#define HEARTH_ORIENTED_H

#include <cmath>
#include <vector>

#include "hearth_heat_kernels.h"
#include "hearth_sphere_cells.h"

namespace hearth {

// Largest sub-step as a share of the explicit stability limit.
const double kStabilityMargin = 0.5;

// ------------------------------------------------------------- quaternions
// q = (w, x, y, z), unit; it turns body-frame vectors into the space frame:
// v_space = q v_body q*.

inline void quat_multiply(const double *a, const double *b, double *out) {
  const double w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  const double x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  const double y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  const double z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
  out[0] = w;
  out[1] = x;
  out[2] = y;
  out[3] = z;
}

// Turn q by the space-frame angular velocity omega [rad/s] over dt [s]:
// q <- exp(dt omega / 2) q, the exact rotation for constant omega; renormalised.
inline void quat_advance(double *q, const double *omega, double dt) {
  const double wx = omega[0], wy = omega[1], wz = omega[2];
  const double rate = std::sqrt(wx * wx + wy * wy + wz * wz);
  if (rate * dt == 0.0) return;
  const double half = 0.5 * rate * dt, s = std::sin(half) / rate;
  const double r[4] = {std::cos(half), s * wx, s * wy, s * wz};
  double out[4];
  quat_multiply(r, q, out);
  const double n = std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2] + out[3] * out[3]);
  for (int k = 0; k < 4; k++) q[k] = out[k] / n;
}

// The body-frame components of the space-frame vector v: q* v q.
inline void space_to_body(const double *q, const double *v, double *out) {
  const double w = q[0], x = -q[1], y = -q[2], z = -q[3];  // q*
  // t = 2 (u x v), out = v + w t + u x t, u = vector part of q*
  const double tx = 2 * (y * v[2] - z * v[1]), ty = 2 * (z * v[0] - x * v[2]),
               tz = 2 * (x * v[1] - y * v[0]);
  out[0] = v[0] + w * tx + (y * tz - z * ty);
  out[1] = v[1] + w * ty + (z * tx - x * tz);
  out[2] = v[2] + w * tz + (x * ty - y * tx);
}

// The same the other way: q v q*.
inline void body_to_space(const double *q, const double *v, double *out) {
  const double conj[4] = {q[0], -q[1], -q[2], -q[3]};
  space_to_body(conj, v, out);
}

// ------------------------------------------------------ cell conduction

// The conduction network of one particle: n_r shells, the outer n_cs of them
// split into n_c cells, the inner n_r - n_cs one node each (the direction
// matters where the surface's hot spots reach, a diffusion length or so).
// Node index: inner shell k (k < k0 = n_r - n_cs) at k; cell c of outer
// shell k at k0 + (k - k0) n_c + c.  With n_cs = n_r every shell has cells.
struct OrientedProperties {
  int n_r, n_c, n_cs, k0;
  std::vector<double> C;    // per shell: the heat capacity of one node (cell) [J/K]
  std::vector<double> G_r;  // per shell k < n_r - 1: to shell k+1, per node of the outer one [W/K]
  std::vector<double> G_t;  // per shell: lambda dr [W/K], times e/d of each face
  double limit_internal;    // min over nodes of C / sum of internal G [s]
  // a surface cell's resistance from the surface to its node at the shell's
  // mid radius m, n_c (1/m - 1/R) / (4 pi lambda) [K/W], in series with its sources
  double R_half;
  // the network as a flat list of links a-b with conductance g [W/K], and 1/C per node
  std::vector<int> link_a, link_b;
  std::vector<double> link_g, inv_C;
  // the same links seen from each node i, in the list's order: its partners
  // in_other[in_first[i] .. in_first[i + 1]) with conductances in_g, so that
  // the conduction gathers each node's flow (the sum in the list's order:
  // the same sum, to the bit, as adding each link's flow to both ends)
  std::vector<int> in_first, in_other;
  std::vector<double> in_g;

  int nodes() const { return k0 + n_cs * n_c; }
  int node(int k, int c) const { return k < k0 ? k : k0 + (k - k0) * n_c + c; }
  int surface(int c) const { return node(n_r - 1, c); }
};

inline void oriented_properties(const SphereCells &cells, int n_r, int n_cs, double radius,
                                double mass, double cp, double lambda, OrientedProperties &p) {
  const int n_c = cells.size();
  p.n_r = n_r;
  p.n_c = n_c;
  p.n_cs = n_cs;
  p.k0 = n_r - n_cs;
  p.C.assign(n_r, 0.0);
  p.G_r.assign(n_r > 1 ? n_r - 1 : 1, 0.0);
  p.G_t.assign(n_r, 0.0);
  const double dr = radius / n_r;
  p.R_half = n_c * (1.0 / ((n_r - 0.5) * dr) - 1.0 / radius) / (4.0 * kPi * lambda);
  for (int k = 0; k < n_r; k++) {
    p.C[k] = mass * cp * shell_volume_fraction(k, n_r) / (k < p.k0 ? 1 : n_c);
    p.G_t[k] = k < p.k0 ? 0.0 : lambda * dr;
  }
  for (int k = 0; k < n_r - 1; k++)
    p.G_r[k] = shell_conductance(k, n_r, radius, lambda) / (k + 1 < p.k0 ? 1 : n_c);
  // the links, once: the inner chain, inner to the first outer shell's cells,
  // the outer shells' columns, and the faces within each outer shell
  p.link_a.clear();
  p.link_b.clear();
  p.link_g.clear();
  for (int k = 0; k + 1 < n_r; k++) {
    const int width = k + 1 < p.k0 ? 1 : n_c;
    for (int c = 0; c < width; c++) {
      p.link_a.push_back(p.node(k, c));
      p.link_b.push_back(p.node(k + 1, c));
      p.link_g.push_back(p.G_r[k]);
    }
  }
  for (int k = p.k0; k < n_r; k++) {
    for (int c = 0; c < n_c; c++) {
      const std::vector<CellFace> &f = cells.faces(c);
      for (size_t j = 0; j < f.size(); j++) {
        if (f[j].other < c) continue;  // each face once
        p.link_a.push_back(p.node(k, c));
        p.link_b.push_back(p.node(k, f[j].other));
        p.link_g.push_back(p.G_t[k] * f[j].edge / f[j].distance);
      }
    }
  }
  // each node's links in the list's order (a counting sort by end)
  p.in_first.assign(p.nodes() + 1, 0);
  for (size_t l = 0; l < p.link_g.size(); l++) {
    p.in_first[p.link_a[l] + 1]++;
    p.in_first[p.link_b[l] + 1]++;
  }
  for (int i = 0; i < p.nodes(); i++) p.in_first[i + 1] += p.in_first[i];
  p.in_other.assign(2 * p.link_g.size(), 0);
  p.in_g.assign(2 * p.link_g.size(), 0.0);
  std::vector<int> fill(p.in_first.begin(), p.in_first.end() - 1);
  for (size_t l = 0; l < p.link_g.size(); l++) {
    const int a = p.link_a[l], b = p.link_b[l];
    p.in_other[fill[a]] = b;
    p.in_g[fill[a]++] = p.link_g[l];
    p.in_other[fill[b]] = a;
    p.in_g[fill[b]++] = p.link_g[l];
  }
  p.inv_C.assign(p.nodes(), 0.0);
  for (int k = 0; k < n_r; k++)
    for (int c = 0; c < (k < p.k0 ? 1 : n_c); c++) p.inv_C[p.node(k, c)] = 1.0 / p.C[k];
  // the stability limit from the same links: min over nodes of C / sum of their G
  std::vector<double> g_sum(p.nodes(), 0.0);
  for (size_t l = 0; l < p.link_g.size(); l++) {
    g_sum[p.link_a[l]] += p.link_g[l];
    g_sum[p.link_b[l]] += p.link_g[l];
  }
  p.limit_internal = 1e300;
  for (int i = 0; i < p.nodes(); i++)
    if (g_sum[i] > 0.0)
      p.limit_internal = std::fmin(p.limit_internal, 1.0 / (p.inv_C[i] * g_sum[i]));
}

// Heat sources of the surface cells for one thermal step: per surface cell
// an implicit-form conductance g[c] [W/K] to a source temperature sum
// s[c] = sum g_j T_j [W] (walls, loss), and an explicit flow q[c] [W]
// (particle-particle, fixed over the step).
struct SurfaceSources {
  std::vector<double> g, s, q;
  void reset(int n_c) {
    g.assign(n_c, 0.0);
    s.assign(n_c, 0.0);
    q.assign(n_c, 0.0);
  }
};

// Sub-steps the internal conduction over dt [s] needs (explicit stability
// with kStabilityMargin).
inline int oriented_substeps(const OrientedProperties &p, double dt) {
  const int n = static_cast<int>(std::ceil(dt / (kStabilityMargin * p.limit_internal)));
  return n < 1 ? 1 : n;
}

// The sources of one thermal step of dt [s] into the surface cells, each
// cell on its own by backward Euler: T' = (C T + dt (s + q)) / (C + dt g).
// Adds to T_dt[c] the time integral of surface cell c's temperature over the
// step in the same scheme, T' dt [K s], from which the caller books exactly
// what each source delivered: g (T_j dt - T_dt) for an implicit-form source,
// q dt for an explicit one (their sum is C (T' - T)).
inline void oriented_source_step(const OrientedProperties &p, const SurfaceSources &src, double dt,
                                 double *T, double *T_dt) {
  const int surface = p.surface(0);
  const double C = p.C[p.n_r - 1];
  for (int c = 0; c < p.n_c; c++) {
    double &Ti = T[surface + c];
    Ti = (C * Ti + dt * (src.s[c] + src.q[c])) / (C + dt * src.g[c]);
    T_dt[c] += Ti * dt;
  }
}

// Conduction inside the particle over dt [s], no sources: explicit sub-steps
// (oriented_substeps), each node gathering its links' flows g (T_other - T_i)
// from the old temperatures, then all nodes advanced. work: p.nodes() doubles.
inline void oriented_conduct(const OrientedProperties &p, double dt, double *T, double *work) {
  const int nodes = p.nodes();
  const int nsub = oriented_substeps(p, dt);
  const double h = dt / nsub;
  double *dQ = work;
  const int *first = p.in_first.data(), *other = p.in_other.data();
  const double *g = p.in_g.data(), *inv_C = p.inv_C.data();
  for (int s = 0; s < nsub; s++) {
    for (int i = 0; i < nodes; i++) {
      const double Ti = T[i];
      double q = 0.0;
      for (int e = first[i]; e < first[i + 1]; e++) q += g[e] * (T[other[e]] - Ti);
      dQ[i] = q;
    }
    for (int i = 0; i < nodes; i++) T[i] += h * inv_C[i] * dQ[i];
  }
}

// One thermal step of dt [s] of the node temperatures T[p.nodes()] [K]: the
// sources, then the conduction over the same dt.
inline void oriented_step(const OrientedProperties &p, const SurfaceSources &src, double dt,
                          double *T, double *work, double *T_dt) {
  oriented_source_step(p, src, dt, T, T_dt);
  oriented_conduct(p, dt, T, work);
}

// What the sources delivered over a step of dt with the time integrals T_dt
// of oriented_step [J]: the implicit-form part (walls, loss) and the explicit part.
inline void oriented_source_heat(const SurfaceSources &src, int n_c, double dt, const double *T_dt,
                                 double &heat_g, double &heat_q) {
  heat_g = heat_q = 0.0;
  for (int c = 0; c < n_c; c++) {
    heat_g += src.s[c] * dt - src.g[c] * T_dt[c];
    heat_q += src.q[c] * dt;
  }
}

// Sum of x[0..n-1] in four interleaved partial sums (the sums below run
// every update for every particle: one serial chain of additions would be
// their cost).
inline double sum4(const double *x, int n) {
  double a = 0.0, b = 0.0, c = 0.0, d = 0.0;
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    a += x[i];
    b += x[i + 1];
    c += x[i + 2];
    d += x[i + 3];
  }
  for (; i < n; i++) a += x[i];
  return (a + b) + (c + d);
}

// Mean over the nodes of one shell [K].
inline double shell_mean(const OrientedProperties &p, const double *T, int k) {
  if (k < p.k0) return T[k];
  return sum4(T + p.node(k, 0), p.n_c) / p.n_c;
}

// Stored heat of a particle, sum C T over the nodes [J].
inline double oriented_energy(const OrientedProperties &p, const double *T) {
  double E = 0.0;
  for (int k = 0; k < p.n_r; k++) E += p.C[k] * (k < p.k0 ? T[k] : sum4(T + p.node(k, 0), p.n_c));
  return E;
}

// Stored heat of the surface cells alone, C sum T [J] (what a source step changes).
inline double surface_energy(const OrientedProperties &p, const double *T) {
  return p.C[p.n_r - 1] * sum4(T + p.surface(0), p.n_c);
}

}  // namespace hearth

#endif
