"""The paper's values the study table sits next to (section 4.2, Table A2)."""
import math

from postprocess.study import paper_adiabatic_temperature, paper_sigma


def test_paper_values():
    assert paper_sigma(45, 10) == 2.8 and paper_sigma(0, 100) == 0.2 and paper_sigma(90, 30) == 1.8
    assert math.isnan(paper_sigma(15, 10))       # the paper gives 0, 45, 90 only
    assert math.isnan(paper_sigma(45, 20))
    assert paper_adiabatic_temperature(30) == 341.99
    assert math.isnan(paper_adiabatic_temperature(20))
