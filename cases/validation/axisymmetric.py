"""An independent reference for orientation-resolved particles:
transient conduction in a sphere heated through a polar cap, axisymmetric.

A sphere of radius R at T_0 rests on a floor at T_f.  The contact's
conductance H [W/K] (Vargas-McCarthy, as in the DEM) is spread evenly over a
polar cap of half-angle θ_f around the contact point (`cap_heating`): per
unit area h = H / A_cap, the local flux h (T_f − T_s(θ)); or, as the DEM's
cells do, the gas layer by its footprint, analytic per band
(`gas_layer_heating`, `gas_layer_shares`); a bed-wide loss share
g_loss [W/K] may act likewise over the whole surface against T_amb.
Inside, ρ c ∂T/∂t = λ ∇²T in (r, θ), θ = 0 at the contact.

Finite volumes on a uniform (r, θ) grid, backward Euler, the sparse matrix
factorised once (scipy.sparse.linalg.splu).  The surface of an
outer cell is reached through its half cell, so its boundary conductance is
the surface's in series with λ a / (Δr / 2), and its surface temperature
T_s = T_c + q'' Δr / (2 λ).  Tests: tests/cases/validation/test_axisymmetric.py
(energy balance; the whole-surface case against the classical series
solution of a sphere with a surface conductance; grid convergence).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import sparse
from scipy.sparse.linalg import splu


@dataclass(frozen=True)
class Sphere:
    radius: float          # m
    conductivity: float    # W/(m K)
    density: float         # kg/m^3
    heat_capacity: float   # J/(kg K)
    T_initial: float       # K

    @property
    def diffusivity(self) -> float:
        return self.conductivity / (self.density * self.heat_capacity)


@dataclass
class CapHeating:
    """Output every ``every`` steps: times [s], surface temperature at the
    contact pole and at the top pole, area-mean surface and volume-mean
    temperatures [K], heat delivered so far [J]."""
    t_s: np.ndarray
    contact_pole_K: np.ndarray
    top_pole_K: np.ndarray
    surface_mean_K: np.ndarray
    volume_mean_K: np.ndarray
    heat_in_J: np.ndarray
    stored_J: np.ndarray
    probes_K: np.ndarray         # (times, probes): volume means over the probes' regions
    contact_heat_J: np.ndarray   # heat delivered by the contact alone so far [J]


def cap_heating(sphere: Sphere, H: float, T_floor: float, cap_half_angle: float,
                seconds: float, dt: float, n_r: int = 60, n_theta: int = 180,
                g_loss: float = 0.0, T_ambient: float | None = None,
                every: int = 1, probes=()) -> CapHeating:
    """The sphere heated through a polar cap of half-angle ``cap_half_angle``
    [rad] (π: the whole surface) with conductance H [W/K] from T_floor [K].
    probes: regions (r_low, r_high [m], θ_low, θ_high [rad], θ from the
    contact) whose volume-mean temperature is reported."""
    if not 0 < cap_half_angle <= math.pi:
        raise ValueError(f"cap half-angle must be in (0, pi] rad, got {cap_half_angle}")
    th = np.linspace(0.0, math.pi, n_theta + 1)
    cap_hi = np.clip(np.cos(th[:-1]), math.cos(cap_half_angle), 1.0)
    cap_lo = np.clip(np.cos(th[1:]), math.cos(cap_half_angle), 1.0)
    R = sphere.radius
    in_cap = 2 * math.pi * R * R * (cap_hi - cap_lo)
    A_cap = in_cap.sum()
    dr = R / n_r
    # H spread evenly over the cap, h = H / A_cap per m^2, in series with
    # the half cell from the surface to the outer cell centre
    g_cap = in_cap / (A_cap / H + dr / (2 * sphere.conductivity))
    return _heating(sphere, g_cap, T_floor, seconds, dt, n_r, n_theta, g_loss, T_ambient,
                    every, probes)


def gas_layer_shares(theta_faces: np.ndarray, sin_theta_c: float) -> np.ndarray:
    """The gas layer's share of each band between the polar faces
    ``theta_faces`` [rad] (θ from the contact), the footprint of the DEM's
    cells (liggghts_plugin/physics/hearth_footprint.h, a flat floor): flux
    tubes along the contact axis through the gap h = r (1 − cos θ), λ_g / h
    per projected area, so per unit surface ∝ cos θ / (1 − cos θ) between the
    contact circle (sin θ_c = a_c / r) and the rim θ = π/2; with x = 1 − cos θ
    the share within x is Φ(x) = ln(x / x_c) − (x − x_c), normalised by Φ(1)."""
    cos_c = math.sqrt(1.0 - sin_theta_c ** 2)
    x_c = sin_theta_c ** 2 / (1.0 + cos_c)
    x = np.clip(1.0 - np.cos(theta_faces), x_c, 1.0)
    phi = np.log(x / x_c) - (x - x_c)
    return np.diff(phi) / (math.log(1.0 / x_c) - (1.0 - x_c))


def gas_layer_heating(sphere: Sphere, H_solid: float, H_gas: float, sin_theta_c: float,
                      T_floor: float, seconds: float, dt: float, n_r: int = 60,
                      n_theta: int = 180, g_loss: float = 0.0, T_ambient: float | None = None,
                      every: int = 1, probes=()) -> CapHeating:
    """The sphere on a flat floor at T_floor [K] with the footprint of the DEM's
    cells: the solid contact H_solid [W/K] (eq. 4) evenly over the contact
    circle (sin θ_c = a_c / r), the gas layer H_gas [W/K] (eqs. 9-11) by
    :func:`gas_layer_shares`; each band's share in series with its half cell."""
    R = sphere.radius
    th = np.linspace(0.0, math.pi, n_theta + 1)
    area = 2 * math.pi * R * R * (np.cos(th[:-1]) - np.cos(th[1:]))
    theta_c = math.asin(sin_theta_c)
    disc = np.clip(np.cos(th[:-1]), math.cos(theta_c), 1) - np.clip(np.cos(th[1:]),
                                                                   math.cos(theta_c), 1)
    h = H_solid * disc / disc.sum() + H_gas * gas_layer_shares(th, sin_theta_c)
    dr = R / n_r
    g = np.where(h > 0, 1.0 / (1.0 / np.where(h > 0, h, 1.0) + dr / (2 * sphere.conductivity * area)),
                 0.0)
    return _heating(sphere, g, T_floor, seconds, dt, n_r, n_theta, g_loss, T_ambient, every,
                    probes)


def _heating(sphere: Sphere, g_cap: np.ndarray, T_floor: float, seconds: float, dt: float,
             n_r: int, n_theta: int, g_loss: float, T_ambient: float | None, every: int,
             probes) -> CapHeating:
    """The solve: per outer band the contact's conductance g_cap [W/K] to
    T_floor (the half cell included), the loss over the whole surface."""
    R, lam = sphere.radius, sphere.conductivity
    rho_c = sphere.density * sphere.heat_capacity
    T_amb = sphere.T_initial if T_ambient is None else T_ambient
    r = np.linspace(0.0, R, n_r + 1)                    # radial faces
    th = np.linspace(0.0, math.pi, n_theta + 1)         # polar faces, 0 at the contact
    dr, dth = R / n_r, math.pi / n_theta
    rc = 0.5 * (r[:-1] + r[1:])
    band = np.cos(th[:-1]) - np.cos(th[1:])             # solid angle / (2 pi) of each band
    vol = (2 * math.pi / 3) * np.outer(r[1:] ** 3 - r[:-1] ** 3, band)
    C = rho_c * vol                                     # (n_r, n_theta) [J/K]
    idx = np.arange(n_r * n_theta).reshape(n_r, n_theta)
    rows, cols, vals = [], [], []

    def couple(a, b, g):
        rows.extend([a, b, a, b])
        cols.extend([a, b, b, a])
        vals.extend([g, g, -g, -g])

    # radial faces between cells i and i+1 at r[i+1]
    g_r = lam * 2 * math.pi * np.outer(r[1:-1] ** 2, band) / dr
    for i in range(n_r - 1):
        for j in range(n_theta):
            couple(idx[i, j], idx[i + 1, j], g_r[i, j])
    # polar faces between bands j and j+1 at th[j+1]
    g_t = lam * math.pi * np.outer(r[1:] ** 2 - r[:-1] ** 2, np.sin(th[1:-1])) / (rc[:, None] * dth)
    for i in range(n_r):
        for j in range(n_theta - 1):
            couple(idx[i, j], idx[i, j + 1], g_t[i, j])
    K = sparse.csr_matrix((vals, (rows, cols)), shape=(idx.size, idx.size))

    area = 2 * math.pi * R * R * band
    outer = idx[-1]
    # the loss: g_loss spread evenly over the whole surface, likewise
    g_area = g_loss / (4 * math.pi * R * R)
    g_loss_cell = area / (1 / g_area + dr / (2 * lam)) if g_loss > 0 else np.zeros(n_theta)
    diag = sparse.diags(C.ravel() / dt)
    boundary = sparse.csr_matrix((g_cap + g_loss_cell, (outer, outer)), shape=K.shape)
    lu = splu((diag + K + boundary).tocsc())
    src = np.zeros(idx.size)
    src[outer] += g_cap * T_floor + g_loss_cell * T_amb

    # probe weights: each cell's volume inside the region (r^3 and cos theta overlaps)
    weights = []
    for r_lo, r_hi, t_lo, t_hi in probes:
        fr = np.clip(np.minimum(r[1:], r_hi) ** 3 - np.maximum(r[:-1], r_lo) ** 3, 0, None)
        ft = np.clip(np.cos(np.maximum(th[:-1], t_lo)) - np.cos(np.minimum(th[1:], t_hi)), 0, None)
        wgt = np.outer(fr, ft)
        weights.append(wgt.ravel() / wgt.sum())
    T = np.full(idx.size, sphere.T_initial)
    E0 = float((C.ravel() * T).sum())
    steps = int(round(seconds / dt))
    out = {k: [] for k in ("t", "contact", "top", "surface", "volume", "heat", "stored", "probes",
                           "contact_heat")}
    heat = contact_heat = 0.0

    def record(t):
        Tc = T.reshape(n_r, n_theta)
        # inward heat through each outer face, then the half cell to the surface
        q = g_cap * (T_floor - Tc[-1]) - g_loss_cell * (Tc[-1] - T_amb)
        Ts = Tc[-1] + q / area * dr / (2 * lam)
        out["t"].append(t)
        out["contact"].append(Ts[0])
        out["top"].append(Ts[-1])
        out["surface"].append(float((Ts * area).sum() / area.sum()))
        out["volume"].append(float((Tc * vol).sum() / vol.sum()))
        out["heat"].append(heat)
        out["stored"].append(float((C.ravel() * T).sum()) - E0)
        out["probes"].append([float(wgt @ T) for wgt in weights])
        out["contact_heat"].append(contact_heat)

    record(0.0)
    for n in range(1, steps + 1):
        T = lu.solve(C.ravel() / dt * T + src)
        Tc = T.reshape(n_r, n_theta)
        heat += float((g_cap * (T_floor - Tc[-1]) - g_loss_cell * (Tc[-1] - T_amb)).sum()) * dt
        contact_heat += float((g_cap * (T_floor - Tc[-1])).sum()) * dt
        if n % every == 0 or n == steps:
            record(n * dt)
    return CapHeating(*(np.array(out[k]) for k in ("t", "contact", "top", "surface", "volume",
                                                   "heat", "stored", "probes", "contact_heat")))
