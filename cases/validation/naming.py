"""Names of the replay validation's run folders under one output directory.

For blade angle A (``beta<A>_``): ``replay`` the replayed case, ``coupled``
its fully coupled twin, ``sister`` and ``member<SEED>`` more coupled
realisations from the same state, ``<assignment>`` and ``spread_seed<K>``
the window replayed otherwise, ``longer[N]`` a longer recorded window and
``longer[N]_<name>`` its replays.
"""
from __future__ import annotations

import re
from pathlib import Path

from cases.casedir import SUMMARY
from postprocess.case import run_name, run_prefix


def run_dir(base: Path, angle: float | str, label: str) -> Path:
    """``base/beta<A>_<label>``."""
    return Path(base) / run_name(angle, label)


#: Names of the longer-window recordings of `extend` (betaA_longer, betaA_longer8).
EXTENSION_NAME = re.compile(r"longer\d*")


def is_extension(run: Path) -> bool:
    """A longer-window recording of `extend` (not itself a replay)."""
    return (run / "replay" / "ext.contacts").exists()


def extensions(base: Path, angle: str) -> list[Path]:
    return [run for run in sorted(base.glob(run_prefix(angle) + "longer*")) if is_extension(run)]


def _label(run_name: str) -> str:
    """A variant's label from its directory name after betaA_."""
    name = re.sub(r"^longer\d*_", "", run_name)
    if name.startswith("spread_seed"):
        return f"spread draw {name[len('spread_seed'):]}"
    return name



def coupled_realisations(base: Path, angle: str) -> dict[str, Path]:
    """The finished fully coupled runs of one angle from the same state at the
    window's end: the twin, the sister and the members, by name."""
    runs = {}
    for run in sorted(base.glob(run_prefix(angle) + "*")):
        label = run.name[len(run_prefix(angle)):]
        if (label in ("coupled", "sister") or label.startswith("member")) and \
                (run / SUMMARY).exists():
            runs[label] = run
    return runs
