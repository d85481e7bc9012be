"""Spring-dashpot conversion against the check values of conventions.md 2."""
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
