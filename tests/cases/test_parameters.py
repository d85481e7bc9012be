"""Spring-dashpot conversion against the check values of conventions.md 2."""
import math

import pytest

from cases import parameters as p


@pytest.mark.parametrize("types,m_eff,k_n,gamma_n,kappa,k_t", [
    ((1, 1), 2.97404e-3, 8.17532e4, 1.61113, 0.7179, 5.85380e4),
    ((1, 2), 5.94808e-3, 1.64437e5, 5.70386, 0.7216, 1.17671e5),
    ((1, 3), 5.94808e-3, 1.64437e5, 5.70386, 0.7199, 1.17392e5),
    ((1, 4), 5.94808e-3, 1.64437e5, 5.70386, 0.7199, 1.17392e5),
])
def test_check_values(types, m_eff, k_n, gamma_n, kappa, k_t):
    m = p.sphere_mass()
    got_m_eff = p.effective_mass(m, m if types[1] == 1 else None)
    sd = p.pair_spring_dashpot(*types)
    assert got_m_eff == pytest.approx(m_eff, rel=2e-5)
    assert sd.k_n == pytest.approx(k_n, rel=2e-5)
    assert sd.gamma_n == pytest.approx(gamma_n, rel=2e-5)
    assert sd.kappa == pytest.approx(kappa, abs=6e-5)
    assert sd.k_t == pytest.approx(k_t, rel=1e-4)


def test_pair_matrix_symmetric():
    for i in range(1, 5):
        for j in range(1, 5):
            assert p.pair_spring_dashpot(i, j) == p.pair_spring_dashpot(j, i)


def test_include_scales_only_particle_conductivity():
    base = p.materials_include()
    x1000 = p.materials_include(1000.0)
    line = [row for row in x1000.splitlines() if "thermalConductivity" in row][0]
    assert line.split()[-4:] == ["292", "237", "50", "50"]
    assert len(base.splitlines()) == len(x1000.splitlines())


@pytest.mark.parametrize("name", sorted(p.GENERATED_INCLUDES))
def test_committed_includes_are_current(name):
    """cases/*.in includes are generated: they must match parameters.py."""
    from pathlib import Path
    committed = Path(p.__file__).with_name(name).read_text()
    assert committed == p.GENERATED_INCLUDES[name](), "run: python -m cases.parameters"


def test_time_step_resolves_collision():
    assert p.TIME_STEP == pytest.approx(3e-5)
    assert p.ROTATION_PERIOD == pytest.approx(7.5)


def _pair_values(include: str, name: str) -> list[float]:
    """The 4 x 4 type-pair matrix of one fix property/global of an include."""
    line = [row for row in include.splitlines() if f" {name} " in row and "fix" in row][0]
    return [float(v) for v in line.split()[-16:]]


def test_contact_override_changes_one_input_of_its_pairs():
    """sphere_sphere.sliding_friction=0.5 changes the (1,1) friction only;
    sphere_walls.restitution=0.5 the three wall pairs' damping by eq. A2
    (gamma_n = -2 m_eff ln e_n / t_n, m_eff = m for a wall) and nothing else."""
    base = p.materials_include()
    mu = p.materials_include(contact_overrides=["sphere_sphere.sliding_friction=0.5"])
    a, b = _pair_values(base, "coefficientFriction"), _pair_values(mu, "coefficientFriction")
    assert b[0] == 0.5 and a[0] == 0.3 and a[1:] == b[1:]
    assert "# changed: sphere_sphere.sliding_friction=0.5" in mu
    e = p.materials_include(contact_overrides=["sphere_walls.restitution=0.5"])
    g0, g1 = _pair_values(base, "gamman_abs"), _pair_values(e, "gamman_abs")
    m = p.sphere_mass()
    assert g1[0] == g0[0]                                   # sphere-sphere as Table A1
    for k in (1, 2, 3):                                     # (1,2), (1,3), (1,4)
        assert g1[k] == pytest.approx(-2 * m * math.log(0.5) / 6e-4, rel=1e-9)
        assert g0[k] == pytest.approx(5.70386, rel=2e-5)    # conventions' check value
    assert _pair_values(e, "coefficientFriction") == _pair_values(base, "coefficientFriction")
    # later overrides win, groups overlap
    pairs = p.pair_contacts(["all.rolling_friction=0.04", "sphere_floor.rolling_friction=0.01"])
    assert [pairs[k].rolling_friction for k in sorted(pairs)] == [0.04, 0.01, 0.04, 0.04]


def test_collision_time_sets_the_time_step():
    assert p.time_step_for() == p.TIME_STEP
    assert p.time_step_for(["sphere_sphere.collision_time=3e-4"]) == pytest.approx(1.5e-5)
    assert p.time_step_for(["all.collision_time=1.2e-3"]) == p.TIME_STEP   # never longer
    k = _pair_values(p.materials_include(contact_overrides=["all.collision_time=3e-4"]), "kn")
    assert k[0] == pytest.approx(4 * 8.17532e4, rel=1e-3)                   # k_n ~ 1 / t_n^2


@pytest.mark.parametrize("text,message", [
    ("sphere_sphere.sliding_friction", "takes GROUP.FIELD=VALUE, got 'sphere_sphere.sliding_friction'"),
    ("spheres.sliding_friction=0.5", "no contact group 'spheres' (one of sphere_sphere,"),
    ("sphere_sphere.friction=0.5", "no field 'friction' (one of restitution,"),
    ("sphere_sphere.restitution=1.2", "restitution must be in (0, 1) -, got '1.2'"),
    ("all.sliding_friction=much", "sliding_friction must be in (0, 10) -, got 'much'"),
])
def test_contact_override_errors_name_the_input(text, message):
    with pytest.raises(p.ContactOverrideError) as err:
        p.pair_contacts([text])
    assert message in str(err.value)
