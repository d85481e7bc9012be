"""A case as stages of its record: each stage writes its files into the case
directory and knows from them whether it is done.

- :func:`geometry_stage`: the rig's meshes, ``walls.in`` and ``geometry.json``;
- :func:`bed_stage`: the particles' start positions (``bed.in``) and the
  materials (``materials.in``);
- :func:`prepare_case`: a case directory from its record (both stages and
  ``params.json``), fresh or resumed; cases.run, the replay's other beds and
  the validation all prepare cases through it;
- the coupled deck, the other beds' windows and the replay: cases/replay.py;
  the run to the end without the replay: :func:`coupled_stage`;
- the report: ``python -m postprocess report`` on the finished case.
"""
from __future__ import annotations

import dataclasses
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

from cases import casedir, mixture
from cases.casedir import DEFAULT_THERMO_STEPS, SUMMARY, CaseError
from cases.placement import Placement, create_atoms_include, place_layers
from geometry.analytic_walls import WALLS_INCLUDE, analytic_walls_include
from geometry.build import build_rig
from geometry.rig import RigParameters
from postprocess.case import GEOMETRY, CaseSpec, write_case


@dataclass
class ReplaySettings:
    """How ``--replay`` runs a case (cases/replay.py): not part of the
    physics, so not in the record but in the run's options."""
    assignment: str
    window_revolutions: int
    window_realisations: int
    min_revolutions: int
    max_revolutions: int
    steady_tolerance: float
    pair_tolerance: float
    branch_revolutions: int | None = None   # the other beds branch from the first (cases/replay.py)
    merged_updates: int | None = None       # recorded updates per replayed step (None: by the case)


@dataclass
class RunOptions:
    """How one run of a case is carried out: where, on how many ranks, what it
    prints.  What the case is lives in :class:`postprocess.case.CaseSpec`."""
    out: Path
    ranks: int = 1
    include: str | None = None        # LIGGGHTS file included after fix heat
    thermo_steps: int = DEFAULT_THERMO_STEPS
    resume: bool = False
    quiet: bool = False
    replay: ReplaySettings | None = None


#: Steps per second of the default deck (fast walls, fix heat/shells) measured
#: by `make bench` on the 2-core reference machine (cases/validation/VALIDATION.md):
#: one rank, two ranks.  Only for estimates, until a run has measured its own.
REFERENCE_STEPS_PER_SECOND = {1: 9700.0, 2: 14500.0}
#: Particle-steps per second of hearth-replay with the default merged updates
#: (cases/replay.py MERGED_RUN_SECONDS): the demo's replay advanced 606
#: particles by 1.975e8 steps in 19.3 s (results/demo/replay.log of `make
#: demo`, on a machine 1.7 times slower than the reference machine; update by
#: update it was 8.5e8 on the reference machine).  Only for estimates, until
#: the replay reports its own rate.
REFERENCE_REPLAY_PARTICLE_STEPS_PER_SECOND = 6.2e9


class CaseClock:
    """The time left of a whole case: the coupled steps still to run (the
    warm-up, the window, every other bed) at the coupled rate measured so far,
    plus the replay's steps at its rate, each the reference machine's until
    measured.  Stages book what they have run with :meth:`ran`."""

    def __init__(self, coupled_steps: int, replay_steps: int, particles: int, ranks: int):
        self.coupled_left, self.replay_left = int(coupled_steps), int(replay_steps)
        self.coupled_rate = REFERENCE_STEPS_PER_SECOND.get(ranks, REFERENCE_STEPS_PER_SECOND[2])
        self.replay_rate = REFERENCE_REPLAY_PARTICLE_STEPS_PER_SECOND / max(particles, 1)
        self._mark = None           # (kind, steps reported at the start of the running part, time)

    def start(self, kind: str) -> None:
        """A coupled part or the replay begins (kind 'coupled' or 'replay')."""
        self._mark = (kind, 0, None, 0)

    def advanced(self, steps: int) -> None:
        """The running part has advanced ``steps`` since it began: the steps
        booked, the rate measured from its first report on (start-up and
        settling are not the rate of the steps to come)."""
        kind, booked, t_first, s_first = self._mark
        now = time.time()
        if steps > booked:
            if kind == "coupled":
                self.coupled_left -= steps - booked
            else:
                self.replay_left -= steps - booked
        if t_first is None:
            t_first, s_first = now, steps
        elif now > t_first and steps > s_first:
            rate = (steps - s_first) / (now - t_first)
            if kind == "coupled":
                self.coupled_rate = rate
            else:
                self.replay_rate = rate
        self._mark = (kind, max(steps, booked), t_first, s_first)

    def plan(self, coupled_steps: int | None = None, replay_steps: int | None = None) -> None:
        """What is still to run, known better now (the window starts when the
        bed is steady)."""
        if coupled_steps is not None:
            self.coupled_left = int(coupled_steps)
        if replay_steps is not None:
            self.replay_left = int(replay_steps)

    def left_seconds(self) -> float:
        return max(self.coupled_left, 0) / self.coupled_rate + \
            max(self.replay_left, 0) / self.replay_rate

    def left(self) -> str:
        return f"case left ~{self.left_seconds() / 60:6.1f} min"


def rig_of(spec: CaseSpec) -> RigParameters:
    return RigParameters(**spec.geometry)




def placement_of(spec: CaseSpec) -> Placement:
    """The bed's start positions: a pure function of rig, count, layers and
    seed (a mixture's lattice for its largest diameter)."""
    layers = spec.bed.layers or 1
    diameter = (mixture.largest_diameter(spec.bed.types) if spec.bed.types
                else casedir.particle_diameter(spec))
    return place_layers(rig_of(spec), spec.bed.particles // layers, layers, diameter / 2,
                        spec.seed)


def bed_include(spec: CaseSpec, placement: Placement) -> str:
    """``bed.in``: create_atoms at the placement; a mixture's particles get
    their drawn types, then each type its size and density."""
    if not spec.bed.types:
        return create_atoms_include(placement)
    return create_atoms_include(placement, atom_types=mixture.draw_types(spec.bed.types, spec.seed),
                                after=mixture.size_commands(spec.bed.types))


# ------------------------------------------------------------------ stages

def geometry_done(out: Path) -> bool:
    return (out / "geometry" / GEOMETRY).is_file() and (out / "geometry" / WALLS_INCLUDE).is_file()


def geometry_stage(out: Path, spec: CaseSpec) -> None:
    """The rig's meshes and metadata in ``out/geometry`` (a case prepared
    before the analytic walls gets its walls.in only)."""
    if geometry_done(out):
        return
    if (out / "geometry" / GEOMETRY).is_file():
        (out / "geometry" / WALLS_INCLUDE).write_text(analytic_walls_include(rig_of(spec)))
        return
    build_rig(rig_of(spec), out / "geometry")


def bed_done(out: Path) -> bool:
    return (out / "bed.in").is_file() and (out / "materials.in").is_file()


def bed_stage(out: Path, spec: CaseSpec, placement: Placement | None = None) -> None:
    """``bed.in`` (create_atoms at the placement) and ``materials.in``."""
    if bed_done(out):
        return
    placement = placement or placement_of(spec)
    (out / "bed.in").write_text(bed_include(spec, placement))
    casedir.write_materials(out, spec)


def prepare_case(spec: CaseSpec, options: RunOptions,
                 placement: Placement | None = None) -> tuple[Path, CaseSpec]:
    """The case directory ``options.out`` for ``spec``: wiped and made anew, or
    (``options.resume``) continued from its latest restart with ``spec``'s
    minutes, include and rolling torsion.  Returns (out, the record written)."""
    out = Path(options.out).resolve()
    resume = None
    if options.resume:
        resume = casedir.latest_restart(out)
        if resume is None:
            raise CaseError(f"--resume: no restart file in {out / 'restart'}")
    elif out.exists():
        shutil.rmtree(out)
    for sub in ("dump", "vtk", "restart"):
        (out / sub).mkdir(parents=True, exist_ok=True)
    (out / SUMMARY).unlink(missing_ok=True)    # a run is complete only when this exists
    if resume:
        casedir.set_aside_resumed(out)
        # the record's mechanics (a resumed run may change a contact input):
        # fix property/global is not restored from a restart file
        casedir.write_materials(out, spec)
    else:
        # the record's lattice from the placement that is written (another
        # seed lays another lattice)
        placement = placement or placement_of(spec)
        spec = spec.replace(bed=dataclasses.replace(spec.bed, lattice_sites=placement.sites,
                                                    second_layer=placement.upper_layer))
        geometry_stage(out, spec)
        bed_stage(out, spec, placement)
    if resume and (out / "geometry" / GEOMETRY).is_file():
        geometry_stage(out, spec)              # walls.in of a case from before the analytic walls
    spec = spec.replace(resumed_from=str(resume) if resume else None)
    write_case(out, spec)
    return out, spec


def coupled_stage(out: Path, spec: CaseSpec, options: RunOptions) -> int:
    """The coupled deck to the end of the heating, then summary.json: an exit
    code (0: done)."""
    import sys
    t0 = time.time()
    offset = casedir.screen_size(out / "screen.txt")
    cmd = casedir.deck_command(out, spec, ranks=options.ranks, include=options.include,
                               thermo_steps=options.thermo_steps)
    rc = casedir.run_liggghts(cmd, out, spec.minutes, options.quiet)
    if rc != 0:
        print(f"python -m cases.run: LIGGGHTS failed (exit {rc}); see {out / 'log.liggghts'}; "
              f"resume with --resume", file=sys.stderr)
        return rc
    casedir.merge_resumed(out)
    # LIGGGHTS ends a run stopped by SIGINT/SIGTERM without an error: check the end
    end = casedir.heating_end(out / "screen.txt", offset)
    if end is None or end[0] < end[1]:
        print(f"python -m cases.run: the run stopped early ({end or 'no end line'}); "
              f"resume with --resume", file=sys.stderr)
        return 1
    return casedir.finish(out, t0)
