"""fix heat/shells against independent solutions (real LIGGGHTS runs)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from cases import parameters as p
from postprocess.dumps import read_dump
from tests.conftest import run_deck
from tests.liggghts_plugin import heat_decks as hd

R = hd.PARTICLE_RADIUS
M = p.sphere_mass()
FLOOR_TYPE = p.ATOM_TYPES["floor"]


# ------------------------------------------------ independent Python model
def vm_conductance_wall(F_n: float, particle: p.Material, wall: p.Material,
                        lambda_gas: float) -> float:
    """Eqs. 3-11 for a sphere on a flat wall (r_eff = 2R), written anew."""
    r = 2 * R
    E = 2 * particle.youngs_modulus * wall.youngs_modulus / (
        particle.youngs_modulus + wall.youngs_modulus)
    a = (3 * (1 - particle.poissons_ratio ** 2) * F_n * r / (2 * E)) ** (1 / 3)
    lam = 2 * particle.thermal_conductivity * wall.thermal_conductivity / (
        particle.thermal_conductivity + wall.thermal_conductivity)
    area = 2 * math.pi * r * r * (1 - 0.5 * (a / r) ** 2)
    length = r * r * (1 - math.pi / 4) / (r - a)
    return 2 * lam * a + lambda_gas * area / length


def shell_ode(n: int, lam: float, rho_cp: float, G_surface: float, T_surface_env: float):
    """dT/dt of n equal-thickness shells, surface shell coupled to T_env by G."""
    dr = R / n
    mid = (np.arange(n) + 0.5) * dr
    vol = 4 / 3 * math.pi * (((np.arange(n) + 1) * dr) ** 3 - (np.arange(n) * dr) ** 3)
    C = rho_cp * vol
    G = 4 * math.pi * lam * mid[:-1] * mid[1:] / dr

    def rhs(_t, T):
        q = np.zeros(n)
        flow = G * (T[1:] - T[:-1])      # from shell k+1 into shell k
        q[:-1] += flow
        q[1:] -= flow
        q[-1] += G_surface * (T_surface_env - T[-1])
        return q / C
    return rhs


def shells_from_dump(path, fix_id, n):
    frames = read_dump(path)
    times = np.array([f.timestep for f in frames], dtype=float)
    temps = np.array([[f[f"f_{fix_id}_shells[{k}]"][0] for k in range(1, n + 1)]
                      for f in frames])
    return times, temps


# --------------------------------------------------------------- the tests
def test_sphere_on_heated_floor_follows_shell_equations(tmp_path):
    """One sphere at rest on the floor (F_n = m g): 600 s vs. a Radau solution."""
    k_n = p.pair_spring_dashpot(1, FLOOR_TYPE).k_n
    F_n = M * p.GRAVITY
    z0 = R - F_n / k_n          # overlap such that k_n * delta = m g
    hd.write_rectangle_stl(tmp_path / "floor.stl", -0.05, 0.05, -0.05, 0.05)
    dt, every, nsteps, n = 0.01, 10, 60000, p.SHELLS
    deck = hd.header(dt=dt) + hd.mesh_wall("floor", "floor.stl", FLOOR_TYPE,
                                           p.FLOOR_TEMPERATURE) + hd.wall_gran(["floor"]) + f"""
create_atoms 1 single 0.013 -0.021 {z0:.12g} units box
set atom 1 diameter {2 * R} density {p.POM.density}
fix heat all heat/shells initial_temperature {p.PARTICLE_INITIAL_TEMPERATURE} gas_conductivity {p.AIR_THERMAL_CONDUCTIVITY} every {every}
dump d all custom 6000 shells.dump id {hd.shell_columns('heat', n)}
dump_modify d format {hd.precise_format(n)}
run {nsteps}
"""
    run = run_deck(deck, tmp_path)
    assert run.returncode == 0, run.output
    steps, sim = shells_from_dump(tmp_path / "shells.dump", "heat", n)

    H = vm_conductance_wall(F_n, p.POM, p.ALUMINIUM, p.AIR_THERMAL_CONDUCTIVITY)
    assert H == pytest.approx(7.154e-5 + 1.529e-2, rel=1e-3)  # conventions 3
    rhs = shell_ode(n, p.POM.thermal_conductivity, p.POM.density * p.POM.heat_capacity,
                    H, p.FLOOR_TEMPERATURE)
    times = steps * dt
    ref = solve_ivp(rhs, (0, times[-1]), np.full(n, p.PARTICLE_INITIAL_TEMPERATURE),
                    method="Radau", t_eval=times, rtol=1e-10, atol=1e-10).y.T
    assert sim[-1, -1] - sim[0, -1] > 20.0         # it really heated
    assert np.max(np.abs(sim - ref)) < 0.05


def biot_surface_temperature(t, Bi, alpha, T_i, T_inf, terms=60):
    """Surface temperature of a sphere cooling by convection (series solution)."""
    zetas = []
    for k in range(terms):
        lo, hi = k * math.pi + 1e-9, (k + 1) * math.pi - 1e-9
        zetas.append(brentq(lambda z: 1 - z / math.tan(z) - Bi, lo, hi))
    theta = 0.0
    Fo = alpha * t / R ** 2
    for z in zetas:
        C = 4 * (math.sin(z) - z * math.cos(z)) / (2 * z - math.sin(2 * z))
        theta += C * math.exp(-z * z * Fo) * math.sin(z) / z
    return T_inf + (T_i - T_inf) * theta


def test_loss_only_converges_to_analytic_sphere(tmp_path):
    """Heat loss alone: surface temperature -> Biot series as shells are refined."""
    alpha_A, T_hot = 0.05, 343.15
    lam = p.POM.thermal_conductivity
    Bi = alpha_A / (4 * math.pi * R ** 2) * R / lam
    alpha = lam / (p.POM.density * p.POM.heat_capacity)
    dt, every, nsteps = 0.01, 10, 60000
    errors = {}
    for n in (5, 10, 20, 40):
        deck = hd.header(dt=dt) + f"""
create_atoms 1 single 0 0 0.02 units box
set atom 1 diameter {2 * R} density {p.POM.density}
fix heat all heat/shells initial_temperature {T_hot} gas_conductivity {p.AIR_THERMAL_CONDUCTIVITY} shells {n} every {every} heat_loss {alpha_A} {p.AMBIENT_TEMPERATURE}
dump d all custom 6000 shells.dump id {hd.shell_columns('heat', n)}
dump_modify d format {hd.precise_format(n)}
run {nsteps}
"""
        run = run_deck(deck, tmp_path / f"n{n}")
        assert run.returncode == 0, run.output
        steps, sim = shells_from_dump(tmp_path / f"n{n}" / "shells.dump", "heat", n)
        exact = np.array([biot_surface_temperature(s * dt, Bi, alpha, T_hot,
                                                   p.AMBIENT_TEMPERATURE) for s in steps])
        errors[n] = np.max(np.abs(sim[:, -1] - exact))
    assert sim[-1, -1] < T_hot - 15           # it really cooled
    print("max surface error by shells:", errors)
    ns = sorted(errors)
    # First-order convergence: the surface shell is lumped, so its
    # temperature stands half a shell inside the true surface.
    for a, b in zip(ns, ns[1:]):
        assert 0.4 < errors[b] / errors[a] < 0.6
    assert errors[40] < 0.3


def test_instances_are_independent(tmp_path):
    """A variant riding along gives the same result as when it runs alone."""
    k_n = p.pair_spring_dashpot(1, FLOOR_TYPE).k_n
    z0 = R - M * p.GRAVITY / k_n
    variant = (f"initial_temperature {p.PARTICLE_INITIAL_TEMPERATURE} gas_conductivity "
               f"{p.AIR_THERMAL_CONDUCTIVITY} conductance solid shells 4 every 7 "
               f"heat_loss 0.01 {p.AMBIENT_TEMPERATURE}")
    main = (f"initial_temperature {p.PARTICLE_INITIAL_TEMPERATURE} gas_conductivity "
            f"{p.AIR_THERMAL_CONDUCTIVITY} every 10")
    outputs = {}
    for name, fixes in {
        "alone": f"fix var all heat/shells {variant}\n",
        "together": f"fix heat all heat/shells {main}\n"
                    f"fix var all heat/shells {variant} export_temp no\n",
    }.items():
        wd = tmp_path / name
        wd.mkdir()
        hd.write_rectangle_stl(wd / "floor.stl", -0.05, 0.05, -0.05, 0.05)
        deck = hd.header() + hd.mesh_wall("floor", "floor.stl", FLOOR_TYPE,
                                          p.FLOOR_TEMPERATURE) + hd.wall_gran(["floor"]) + f"""
create_atoms 1 single 0.013 -0.021 {z0:.12g} units box
set atom 1 diameter {2 * R} density {p.POM.density}
{fixes}
dump d all custom 7000 shells.dump id {hd.shell_columns('var', 4)}
dump_modify d format {hd.precise_format(4)}
run 14000
"""
        run = run_deck(deck, wd)
        assert run.returncode == 0, run.output
        outputs[name] = shells_from_dump(wd / "shells.dump", "var", 4)[1]
    assert outputs["alone"][-1, -1] > p.PARTICLE_INITIAL_TEMPERATURE + 0.05
    assert np.array_equal(outputs["alone"], outputs["together"])
