"""Replay settings held to the references as a user runs them: the whole
pipeline of ``python -m cases.run --replay`` from t = 0.

    python -m cases.validation.reference pipeline --angle A --member K \
        [--minutes M] [--min-revolutions N] [--window-revolutions W] \
        [--window-realisations R] [--branch-revolutions D] [--shorten-to W2]

The replays of reference_replays.py cut their windows from a reference's own
trajectory at 1 min; a default that warms up for fewer revolutions, or
records its windows otherwise, is judged here instead: the reference's case
(its angle, loss mode, seed K + 1, dump interval) run by ``cases.run
--replay`` with the candidate settings, in
``results/reference_pipeline/<variant>/beta<A>_member<K>`` (``--resume``
continues it), every dump of it (the coupled part from t = 0, then the
replay) committed as the replay variant ``<variant>`` of that reference
(``cases/validation/reference/replay/beta<A>_member<K>_<variant>``), which
``reference table`` holds to the ensemble criterion like any other.  Its
trajectory shares the reference's placement only: it is another realisation,
the harder test.  The variant's name states its settings:
``case_m<N>_w<W>_r<R>`` (and ``_b<D>`` with branched beds).

``--shorten-to W2`` (after the run of W, one bed): the same case with a
window of W2 < W revolutions, without running the mechanics again: the
first W2 revolutions of the recorded window are the coupled mechanics a
W2 case records (one LIGGGHTS run from the same restart, cut earlier), so
hearth-replay plays them from the window's start state (``--window-end``;
its first cycle is the coupled run, to round-off) and cyclically on; the
dumps before the window are the run's own.
"""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

from cases.casedir import REPO, CaseError
from cases.validation import reference_data as ref
from postprocess.case import is_case

ROOT = REPO / "results" / "reference_pipeline"


def variant_name(min_revolutions: int, window_revolutions: int, realisations: int,
                 branch_revolutions: int | None = None) -> str:
    """The committed name of a pipeline variant, from its settings."""
    name = f"case_m{min_revolutions}_w{window_revolutions}_r{realisations}"
    return name if branch_revolutions is None else f"{name}_b{branch_revolutions}"


PAPER = ref.PAPER_MECHANICS


def run_dir(variant: str, angle: float, member: int, mechanics: str = PAPER) -> Path:
    root = ROOT if mechanics == PAPER else ROOT.with_name(f"{ROOT.name}_{mechanics}")
    return root / variant / ref.name(angle, member)


def case_command(angle: float, member: int, minutes: float, out: Path,
                 settings: list[str], mechanics: str = PAPER) -> list[str]:
    """The cases.run command of the reference's case with replay ``settings``."""
    return [sys.executable, "-m", "cases.run", "--angle", f"{angle:g}", "--mode", "loss",
            "--minutes", f"{minutes:g}", "--seed", str(member + 1),
            "--dump-seconds", f"{ref.DUMP_SECONDS:g}", "--vtk-seconds", "600", "--quiet",
            "--mechanics", mechanics, "--blade-ends", ref.BLADE_ENDS, "--replay", *settings,
            "--out", str(out)]


def run(angle: float, member: int, minutes: float, min_revolutions: int,
        window_revolutions: int, realisations: int,
        branch_revolutions: int | None = None, mechanics: str = PAPER) -> str:
    """Run (or resume) one pipeline variant of one reference and commit its
    statistics; returns the variant's name."""
    variant = variant_name(min_revolutions, window_revolutions, realisations, branch_revolutions)
    out = run_dir(variant, angle, member, mechanics)
    settings = ["--min-revolutions", str(min_revolutions),
                "--window-revolutions", str(window_revolutions),
                "--window-realisations", str(realisations)]
    if branch_revolutions is not None:
        settings += ["--branch-revolutions", str(branch_revolutions)]
    cmd = case_command(angle, member, minutes, out, settings, mechanics)
    if is_case(out):
        cmd.append("--resume")
    print("+", " ".join(cmd), flush=True)
    if subprocess.run(cmd, cwd=REPO).returncode != 0:
        raise CaseError(f"{out}: the case failed; see {out / 'log.liggghts'} and "
                        f"{out / 'replay.log'}")
    collect(out, angle, member, variant, mechanics)
    return variant


def shorten(angle: float, member: int, min_revolutions: int, window_revolutions: int,
            shorter: int, minutes: float, mechanics: str = PAPER) -> str:
    """The pipeline run of a W-revolution window (one bed) replayed with its
    first ``shorter`` revolutions as the window; committed; its variant name."""
    from cases import casedir
    from cases.replay import assignment_options, replay_command
    from postprocess.case import read_case
    from postprocess.runfiles import dump_files, file_step
    source = run_dir(variant_name(min_revolutions, window_revolutions, 1), angle, member,
                     mechanics)
    if not (source / casedir.SUMMARY).exists():
        raise CaseError(f"{source}: not run yet (pipeline with --window-revolutions "
                        f"{window_revolutions} --window-realisations 1 first)")
    if not 1 <= shorter < window_revolutions:
        raise CaseError(f"--shorten-to must be in [1, {window_revolutions - 1}] revolutions, "
                        f"got {shorter}")
    spec = read_case(source)
    start = spec.replay.window[0]
    end = start + shorter * spec.steps_per_revolution
    variant = variant_name(min_revolutions, shorter, 1)
    out = run_dir(variant, angle, member, mechanics)
    if out.exists():
        shutil.rmtree(out)
    (out / "dump").mkdir(parents=True)
    for f in dump_files(source):
        if file_step(f) <= start:
            shutil.copy(f, out / "dump" / f.name)
    window = source / "replay" / "window"
    cmd = replay_command([window.with_suffix(".contacts")], window.with_suffix(".start.state"),
                         casedir.steps_of(minutes * 60), out,
                         dump_every=spec.steps_of(spec.dump_seconds), ledger=out / "ledger.txt",
                         merged_updates=spec.replay.merged_updates or 1,   # as the case replayed
                         options=["--window-end", str(end),
                                  *assignment_options("spread", window)])
    with open(out / "replay.log", "w") as log:
        if subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT).returncode != 0:
            raise CaseError(f"{out}: hearth-replay failed; see {out / 'replay.log'}")
    collect(out, angle, member, variant, mechanics)
    return variant


def collect(out: Path, angle: float, member: int, variant: str, mechanics: str = PAPER) -> None:
    """Commit every dump's statistics of a pipeline run as a replay variant."""
    stats, hist = ref.temperature_rows(out)
    if not stats:
        raise CaseError(f"{out}: no particle dumps to commit")
    base = ref.data_dir(mechanics) / "replay" / f"{ref.name(angle, member)}_{variant}"
    base.parent.mkdir(parents=True, exist_ok=True)
    ref.merge_csv(base.with_name(base.name + ".temperatures.csv"), ref.TEMPERATURE_COLUMNS, stats)
    ref.merge_csv(base.with_name(base.name + ".histogram.csv"), ref.HISTOGRAM_COLUMNS, hist)
    print(f"[{out.name}] committed {base.name} ({len(stats)} dumps)", flush=True)
