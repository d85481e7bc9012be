"""The arm's sense of rotation (geometry/rig.py rotation, cases.run
--rotation): a counterclockwise rig is the clockwise one's mirror image in
the x axis, the deck turns its blades and shaft that way, and the
postprocessing puts the blades where the deck has them."""
from __future__ import annotations

import math

import numpy as np
import pytest

from geometry.rig import GeometryError, RigParameters
from postprocess.case import read_case, read_geometry
from postprocess.dumps import read_dump
from postprocess.rig import Rig
from postprocess.runfiles import dump_files
from postprocess.topview import in_stadium
from tests.conftest import run_case


@pytest.mark.parametrize("arms", [1, 3])
def test_counterclockwise_is_the_mirror_image(arms):
    cw = RigParameters(blade_angle=45, arm_count=arms).blade_placements()
    ccw = RigParameters(blade_angle=45, arm_count=arms, rotation="counterclockwise").blade_placements()
    mirrored = {(round(x, 12), round(-y, 12), round(ux, 12), round(-uy, 12)) for x, y, ux, uy in cw}
    assert {tuple(round(v, 12) for v in b) for b in ccw} == mirrored
    with pytest.raises(GeometryError, match="parameter 'rotation' must be 'clockwise' or"):
        RigParameters(rotation="anticlockwise").validate()


def _arm_rig(rotation: str) -> Rig:
    g = RigParameters(blade_angle=45, rotation=rotation)
    meta = {"parameters": g.to_dict(),
            "derived": {"blade_centres": g.blade_centres(),
                        "blade_axis_to_trailing_end": list(g.blade_axis())}}
    return Rig.from_geometry(meta, 7.5)


def test_the_postprocessing_turns_the_blades_the_same_way():
    """A quarter turn: the clockwise arm's blades lie along -y, the
    counterclockwise arm's along +y, each the other's mirror image."""
    (c_cw, a_cw), (c_ccw, a_ccw) = (_arm_rig(r).blades_at(7.5 / 4)
                                    for r in ("clockwise", "counterclockwise"))
    assert np.allclose(c_cw[:, 0], 0, atol=1e-12) and np.all(c_cw[:, 1] < 0)
    assert np.allclose(c_ccw, c_cw * [1, -1]) and np.allclose(a_ccw, a_cw * [1, -1])


@pytest.mark.parametrize("rotation,sign", [("clockwise", -1), ("counterclockwise", 1)])
def test_the_deck_turns_the_arm_that_way(tmp_path, rotation, sign):
    """300 spheres, half a revolution of a 40 rpm arm: the particles are
    pushed round in the arm's sense (their mean change of polar angle has its
    sign), and at every dump none lies inside a blade where the
    postprocessing draws the blades (it would, turned the wrong way)."""
    out = tmp_path / rotation
    run = run_case("--angle", "45", "--mode", "adiabatic", "--rpm", "40", "--minutes", "0.0125",
                   "--settle-time", "0.02", "--particles", "300", "--rotation", rotation,
                   "--dump-seconds", "0.09375", "--vtk-seconds", "1e9", "--restart-seconds", "1e9",
                   "--quiet", "--out", out)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    spec = read_case(out)
    assert spec.geometry["rotation"] == rotation
    rig = Rig.from_geometry(read_geometry(out), spec.rotation_period_s)
    frames = [read_dump(f)[0].sorted_by_id() for f in dump_files(out)]
    first, last = frames[0], frames[-1]
    turned = np.angle(np.exp(1j * (np.arctan2(last["y"], last["x"])
                                   - np.arctan2(first["y"], first["x"]))))
    assert sign * turned.mean() > 0.01
    for f in frames:
        centres, axes = rig.blades_at(f.timestep * spec.time_step_s)
        for (cx, cy), (ux, uy) in zip(centres, axes):
            inside = in_stadium(f["x"] - cx, f["y"] - cy, ux, uy, rig.blade_half_length,
                                rig.blade_end_radius)
            assert not inside.any(), (f.timestep, np.flatnonzero(inside))
    assert math.isclose(rig.angular_velocity, sign * 2 * math.pi / spec.rotation_period_s)
