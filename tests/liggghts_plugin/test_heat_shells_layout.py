"""Restart layouts, wall_adiabatic, wall_curvature flat on a cylinder and
hearth-replay's --out check (the behaviour added with the split of fix
heat/shells into its parts)."""
from __future__ import annotations

import struct
import subprocess

import pytest

from tests.conftest import run_deck
from tests.liggghts_plugin import test_heat_shells_ledger as ledger_tests
from tests.liggghts_plugin import test_heat_shells_walls as wall_tests
from tests.liggghts_plugin.test_replay import REPLAY

MARK = -1.0e9          # the layout mark of fix_heat_shells.cpp: layout L >= 3 writes MARK - L
N = 400                # steps before and after the restart
# EnergyLedger: every slot, the slots before the near contacts (layouts 2, 3)
# and before the turnover (layout 1)
SLOTS, TURNOVER_SLOTS, BATCH_SLOTS = 12, 10, 6
LAYOUT = 5


def fix_chunk(data: bytes) -> tuple[int, list[float]]:
    """Offset of fix heat/shells' global restart chunk (int size, then doubles) and its values."""
    at = data.find(struct.pack("<d", MARK - LAYOUT))
    assert at > 4 and data.find(struct.pack("<d", MARK - LAYOUT), at + 1) < 0
    size = struct.unpack_from("<i", data, at - 4)[0]
    return at - 4, list(struct.unpack_from(f"<{size // 8}d", data, at))


def with_chunk(data: bytes, values: list[float]) -> bytes:
    at, old = fix_chunk(data)
    new = struct.pack("<i", 8 * len(values)) + struct.pack(f"<{len(values)}d", *values)
    return data[:at] + new + data[at + 4 + 8 * len(old):]


def layouts(v: list[float], model_values: int) -> dict[str, list[float]]:
    """The layout-5 chunk v as layouts 1, 2, 3 and 4 wrote it, and as a future layout 6."""
    nwall, tag, step = int(v[1]), v[2], v[3]
    model = v[4:4 + model_values]
    ledger = v[4 + model_values:4 + model_values + nwall + SLOTS]
    started, discharged, stream_taken = v[4 + model_values + nwall + SLOTS:]
    assert len(ledger) == nwall + SLOTS and started == 1.0 and discharged == 0.0
    assert stream_taken == 0.0            # no feed stream
    assert ledger[-2:] == [0.0, 0.0]      # no near contacts in this bed
    # layout 2 also held the group's content and count, which setup measures again:
    # values no run could use
    return {
        "3": [MARK - 3, nwall, tag, step, *model, *ledger[:nwall + TURNOVER_SLOTS], started,
              discharged],
        "2": [-(nwall + 1), tag, step, *model, *ledger[:nwall + TURNOVER_SLOTS], started,
              1.0e300, -7.0, discharged],
        "1": [nwall, tag, step, *model, *ledger[:nwall + BATCH_SLOTS]],
        "4": [MARK - 4, *v[1:-1]],
        "6": [MARK - 6, *v[1:]],
    }


@pytest.mark.parametrize("model", ["shells", "cells"])
def test_old_restart_layouts_restart_identically(tmp_path, model):
    """A restart written in layout 1, 2, 3 or 4 (before this one) continues
    exactly as the same restart in the current layout; a later layout is
    refused by name."""
    def deck(workdir, **kw):
        d = ledger_tests.bed_deck(workdir, N, walls_kind="primitive", **kw)
        return d.replace(" every 10 ", " cells 8 cell_every 2 every 10 ") if model == "cells" else d

    first = tmp_path / "first"
    run = run_deck(deck(first, write_restart="bed.restart"), first)
    assert run.returncode == 0, run.output
    data = (first / "bed.restart").read_bytes()
    _, v = fix_chunk(data)
    assert int(v[1]) == 7 and int(v[2]) == (-10 if model == "cells" else 10)
    model_values = 3 if model == "cells" else 0
    files = {"5": first / "bed.restart"}
    for name, values in layouts(v, model_values).items():
        files[name] = first / f"layout{name}.restart"
        files[name].write_bytes(with_chunk(data, values))

    outputs = {}
    for name in ("5", "4", "3", "2", "1", "6"):
        work = tmp_path / f"from{name}"
        run = run_deck(deck(work, read_restart=str(files[name])), work)
        if name == "6":
            assert run.returncode != 0
            assert ("restart file holds this fix's state in layout 6; this build reads "
                    "layouts 1 to 5") in run.output
            continue
        assert run.returncode == 0, run.output
        outputs[name] = ((work / "shells.dump").read_text(), run.thermo_rows())
    assert outputs["5"][0].count("ITEM: TIMESTEP") == 2   # at the restart and N steps later
    for older in ("4", "3", "2"):
        assert outputs[older] == outputs["5"], older   # byte for byte: dumps and thermo rows
    assert outputs["1"] == outputs["5"]   # a batch bed: its turnover slots were 0


WARNING = "has no temperature (keyword wall_temperature or wall_zones); it is treated as adiabatic"


def test_wall_adiabatic_declares_a_wall_without_warning(tmp_path):
    """wy1 has no temperature: a warning, unless wall_adiabatic wy1 says it is meant;
    the results are the same, wy1's ledger entry 0."""
    base = ledger_tests.bed_deck(tmp_path / "warned", 200, walls_kind="primitive")
    warned = run_deck(base, tmp_path / "warned")
    assert warned.returncode == 0, warned.output
    assert f"primitive wall 'wy1' {WARNING}" in warned.output
    declared_deck = base.replace("wall_temperature wy0", "wall_adiabatic wy1 wall_temperature wy0")
    assert declared_deck != base
    declared = run_deck(declared_deck, tmp_path / "declared")
    assert declared.returncode == 0, declared.output
    assert WARNING not in declared.output
    assert declared.thermo_rows() == warned.thermo_rows()
    assert declared.thermo_rows()[-1][3 + 6] == 0.0          # f_heat[7]: wy1
    assert ((tmp_path / "declared" / "shells.dump").read_text()
            == (tmp_path / "warned" / "shells.dump").read_text())


@pytest.mark.parametrize("keywords,message", [
    ("wall_adiabatic floor", "keyword wall_adiabatic: primitive wall 'floor' has a temperature"),
    ("wall_adiabatic nowall", "keyword wall_adiabatic: no wall 'nowall' (meshes: none; "
                              "primitive walls: floor wx0 wx1 wy0 wy1)"),
    ("wall_adiabatic wy1 wall_adiabatic wy1",
     "keyword 'wall_adiabatic' must be given once per wall, got 'wy1' twice"),
])
def test_wall_adiabatic_errors(tmp_path, keywords, message):
    deck = ledger_tests.bed_deck(tmp_path, 10, walls_kind="primitive").replace(
        "wall_temperature wy0", f"{keywords} wall_temperature wy0")
    run = run_deck(deck, tmp_path)
    assert run.returncode != 0
    assert message in run.output


def test_wall_curvature_flat_on_a_primitive_cylinder(tmp_path):
    """wall_curvature shaft flat: eq. 7 with an infinite radius, r_eff = 2 r, on the
    sphere outside the shaft (flow column 10: the shaft's H_g, the fifth wall; 1e-4: the
    flows use the surface temperature after the step, as in test_heat_shells_walls)."""
    run = run_deck(wall_tests.zone_deck(shaft_curvature="flat"), tmp_path)
    assert run.returncode == 0, run.output
    flows = wall_tests.read_dump(tmp_path / "flows.dump")[-1]
    p, T0 = wall_tests.p, wall_tests.T0
    F_n = p.pair_spring_dashpot(1, wall_tests.OUTER).k_n * wall_tests.OVERLAP
    Hc, Hg = wall_tests.conductance(F_n, p.STEEL)           # flat: r_eff = 2 r
    convex = wall_tests.conductance(F_n, p.STEEL, wall_tests.R_SHAFT)[1]
    assert flows["f_heat_flows[10]"][4] == pytest.approx(Hg * (313.15 - T0), rel=1e-4)
    assert flows["f_heat_flows[9]"][4] == pytest.approx(Hc * (313.15 - T0), rel=1e-4)
    assert Hg / convex > 1.3                                # not the convex value


def replay(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(REPLAY), *args], capture_output=True, text=True, timeout=60)


def test_replay_out_checked_before_reading_anything(tmp_path):
    """--out DIR: created with DIR/dump if missing, else refused at start-up with
    the path and the reason, before any recording is read or any update made."""
    missing = tmp_path / "no" / "such"
    run = replay("--contacts", str(tmp_path / "x.contacts"), "--state", str(tmp_path / "x.state"),
                 "--until", "100", "--out", str(missing), "--dump-every", "10")
    assert run.returncode == 1
    assert (f"--out: cannot create directory '{missing}' (No such file or directory)"
            in run.stderr)
    assert "x.contacts" not in run.stderr and not run.stdout
    a_file = tmp_path / "file"
    a_file.write_text("")
    run = replay("--contacts", "x.contacts", "--state", "x.state", "--until", "100",
                 "--out", str(a_file))
    assert run.returncode == 1 and f"--out: '{a_file}' is not a directory" in run.stderr
    # a new DIR and DIR/dump are made; then the (missing) recording is the error
    new = tmp_path / "new"
    run = replay("--contacts", str(tmp_path / "x.contacts"), "--state", str(tmp_path / "x.state"),
                 "--until", "100", "--out", str(new), "--dump-every", "10")
    assert run.returncode == 1 and "x.contacts" in run.stderr
    assert (new / "dump").is_dir()


def test_deck_dump_is_the_defined_layout():
    """The hearth deck's particle dump lists the HEARTH_DUMP columns of
    hearth_outputs.def (which hearth-replay writes): the deck names no column
    itself, it dumps ${dump_columns} of outputs.in, which is that list."""
    from cases import parameters as p
    from postprocess import layout
    from tests.conftest import REPO
    deck = (REPO / "cases" / "hearth" / "in.hearth").read_text()
    line = next(ln for ln in deck.splitlines() if ln.startswith("dump particles"))
    assert line.split("particles.*.txt", 1)[1].split() == ["${dump_columns}"]
    outputs = (REPO / "cases" / "outputs.in").read_text()
    expected = layout.dump_columns(layout.shell_columns(p.SHELLS))
    assert f'variable dump_columns index "{expected}"' in outputs
    assert expected.split()[:7] == ["id", "type", "x", "y", "z", "radius", "f_Temp"]


@pytest.mark.parametrize("nprocs", [1, 2])
def test_volume_mean_temperature_is_dumped(tmp_path, nprocs):
    """f_heat_mean, per atom: the volume-mean temperature of the shells,
    sum over k of ((k^3 - (k-1)^3) / N^3) T_k, at setup and after every
    update; it lies between core and surface while the floor heats a particle."""
    import numpy as np

    from postprocess.dumps import read_dump
    from tests.liggghts_plugin import heat_decks as hd
    n = ledger_tests.N_SHELLS
    deck = ledger_tests.bed_deck(tmp_path, 200, extra_fix=(
        f"dump m all custom 100 mean.*.dump id f_heat_mean {hd.shell_columns('heat', n)}\n"
        f"dump_modify m format {hd.precise_format(1 + n)}"))
    run = run_deck(deck, tmp_path, nprocs=nprocs)
    assert run.returncode == 0, run.output
    weights = np.array([(k ** 3 - (k - 1) ** 3) / n ** 3 for k in range(1, n + 1)])
    spread = 0.0
    for step in (0, 100, 200):
        f = read_dump(tmp_path / f"mean.{step}.dump")[0]
        shells = np.column_stack([f[f"f_heat_shells[{k}]"] for k in range(1, n + 1)])
        assert np.max(np.abs(f["f_heat_mean"] - shells @ weights)) < 1e-9
        lo, hi = np.minimum(shells[:, 0], shells[:, -1]), np.maximum(shells[:, 0], shells[:, -1])
        assert np.all(f["f_heat_mean"] >= lo - 1e-12) and np.all(f["f_heat_mean"] <= hi + 1e-12)
        spread = max(spread, float(np.max(hi - lo)))
    assert spread > 1e-3                              # the shells differ: the test can tell
