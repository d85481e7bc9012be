"""The output layout of fix heat/shells and hearth-replay, read from its one
definition, ``liggghts_plugin/physics/hearth_outputs.def`` (the C++ builds its
enums from the same file).

From it follow the columns of ``ledger.txt`` (:data:`LEDGER_COLUMNS`), of
``contact_stats.txt`` (:data:`CONTACT_STAT_COLUMNS`), the per-atom flow
columns, the particle dump's columns (:func:`dump_columns`, the DUMP
entries; hearth-replay writes the same), and the deck's column lists, ``cases/outputs.in``
(:func:`outputs_include`, written by ``python -m cases.parameters``).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from postprocess.errors import HearthError

DEFINITION = Path(__file__).resolve().parents[1] / "liggghts_plugin" / "physics" / "hearth_outputs.def"
_ENTRY = re.compile(r'^HEARTH_(LEDGER|CONTACT_STAT|FLOW|DUMP)\((\w+),\s*(\w+),\s*"([^"]*)"\)\s*$')


class LayoutError(HearthError, ValueError):
    """hearth_outputs.def cannot be read (names the file and line)."""


@dataclass(frozen=True)
class Entry:
    kind: str          # LEDGER, CONTACT_STAT, FLOW or DUMP
    ident: str         # the C++ enum suffix
    column: str        # the column name in the files Python reads
    text: str          # what it is, with units


def read_definition(path: Path = DEFINITION) -> dict[str, list[Entry]]:
    """Entries of the definition by kind, in order."""
    out: dict[str, list[Entry]] = {"LEDGER": [], "CONTACT_STAT": [], "FLOW": [], "DUMP": []}
    for k, line in enumerate(Path(path).read_text().splitlines(), start=1):
        line = line.strip()
        if not line or line.startswith("//"):
            continue
        m = _ENTRY.match(line)
        if not m:
            raise LayoutError(f"{path}:{k}: expected HEARTH_<KIND>(ID, column, \"text\"), "
                              f"got {line!r}")
        out[m.group(1)].append(Entry(*m.groups()))
    return out


_DEF = read_definition()

#: The walls of cases/hearth/in.hearth in fix wall/gran order: the deck's
#: mesh fix IDs (cases/outputs.in hands them to the deck).
HEARTH_WALLS = ("floor", "shaft", "blades", "zone1", "zone2", "zone3", "zone4", "lid")
#: Energy in from each wall [J]: ledger columns 1..M.
WALL_COLUMNS = [f"E_{w}_J" for w in HEARTH_WALLS]
#: Columns of ledger.txt after the step.
LEDGER_COLUMNS = ["t_min", "mean_surface_temperature_K", *WALL_COLUMNS,
                  *(e.column for e in _DEF["LEDGER"])]
#: Columns of contact_stats.txt.
CONTACT_STAT_COLUMNS = ["step", "t_min", *(e.column for e in _DEF["CONTACT_STAT"])]
#: Number of flow columns after the per-wall (H_c, H_g) pairs.
FLOW_TAIL = [e.column for e in _DEF["FLOW"]]


def vector_indices(kind: str, nwall: int = len(HEARTH_WALLS)) -> list[int]:
    """1-based indices into fix heat/shells' global vector of the entries of
    ``kind``: "WALLS" (energy per wall), "LEDGER" or "CONTACT_STAT"."""
    n_ledger, n_stats = len(_DEF["LEDGER"]), len(_DEF["CONTACT_STAT"])
    if kind == "WALLS":
        return list(range(1, nwall + 1))
    if kind == "LEDGER":
        return list(range(nwall + 1, nwall + n_ledger + 1))
    if kind == "CONTACT_STAT":
        return list(range(nwall + n_ledger + 1, nwall + n_ledger + n_stats + 1))
    raise ValueError(f"kind must be WALLS, LEDGER or CONTACT_STAT, got {kind!r}")


def ledger_index(column: str, nwall: int = len(HEARTH_WALLS)) -> int:
    """1-based index into fix heat/shells' global vector of a LEDGER entry's column name."""
    names = [e.column for e in _DEF["LEDGER"]]
    if column not in names:
        raise ValueError(f"ledger column must be one of {', '.join(names)}, got {column!r}")
    return vector_indices("LEDGER", nwall)[names.index(column)]


def flow_index(column: str, nwall: int = len(HEARTH_WALLS)) -> int:
    """1-based column of f_ID_flows for a FLOW entry's column name."""
    if column not in FLOW_TAIL:
        raise ValueError(f"flow column must be one of {', '.join(FLOW_TAIL)}, got {column!r}")
    return 2 * nwall + FLOW_TAIL.index(column) + 1


def dump_flow_columns(fix: str = "heat") -> str:
    """The dump's FLOWS group: f_ID_flows of the first wall's H_c and H_g,
    then every FLOW entry (hearth_outputs.h dump_flow_columns, the replay's)."""
    return " ".join(f"f_{fix}_flows[{k}]" for k in [1, 2] + [flow_index(c) for c in FLOW_TAIL])


def dump_columns(model_columns: str, fix: str = "heat") -> str:
    """The particle dump's columns, the DUMP entries in order: ``model_columns``
    (:func:`shell_columns`, with cells then :func:`cell_columns`) for the
    MODEL group, :func:`dump_flow_columns` for FLOWS."""
    groups = {"MODEL": model_columns, "FLOWS": dump_flow_columns(fix)}
    return " ".join(groups.get(e.ident, e.column) for e in _DEF["DUMP"])


def shell_columns(shells: int, fix: str = "heat") -> str:
    """The dump columns of every shell, core first: f_ID_shells[1..N]."""
    return " ".join(f"f_{fix}_shells[{k}]" for k in range(1, shells + 1))


def cell_columns(shells: int, cells: int, fix: str = "heat", cell_shells: int | None = None) -> str:
    """With ``cells`` (orientation-resolved particles): the surface shell's
    cells and the orientation quaternion f_ID_orientation[1..4]
    (liggghts_plugin/README.md: the inner shells - cell_shells one value
    each, then the cell_shells outer shells' cells, the surface last)."""
    outer = shells if cell_shells is None else cell_shells
    first = (shells - outer) + (outer - 1) * cells
    return " ".join([f"f_{fix}_cells[{first + c + 1}]" for c in range(cells)] +
                    [f"f_{fix}_orientation[{k}]" for k in range(1, 5)])


def outputs_include(shells: int, fix: str = "heat") -> str:
    """The deck's column lists for fix heat/shells ID ``fix`` (string
    variables, substituted with ${name} in cases/hearth/in.hearth; the shell
    dump's columns an index variable, which -var replaces for another model)."""
    values = {
        "wall_meshes": (" ".join(HEARTH_WALLS), "the walls, in fix wall/gran (= ledger) order"),
        "wall_mesh_count": (str(len(HEARTH_WALLS)), "how many"),
        "ledger_values": (" ".join(f"f_{fix}[{k}]" for k in vector_indices("WALLS") +
                                   vector_indices("LEDGER")),
                          "energy per wall, then " + ", ".join(e.column for e in _DEF["LEDGER"])),
        "contact_stat_values": (" ".join(f"f_{fix}[{k}]" for k in vector_indices("CONTACT_STAT")),
                                ", ".join(e.column for e in _DEF["CONTACT_STAT"])),
        "thermo_values": (" ".join(f"f_{fix}[{k}]" for k in
                                   (1, ledger_index("E_stored_J"), ledger_index("E_closure_J"))),
                          "progress: energy from the floor, stored, closure"),
    }
    lines = ["# generated by python -m cases.parameters from liggghts_plugin/physics/"
             "hearth_outputs.def (postprocess/layout.py): do not edit"]
    for name, (value, what) in values.items():
        lines.append(f"# {name}: {what}")
        lines.append(f'variable {name} string "{value}"')
    lines.append("# dump_columns: the particle dump, the DUMP entries with every shell, core first "
                 "(default shell count; -var overrides)")
    lines.append(f'variable dump_columns index "{dump_columns(shell_columns(shells, fix), fix)}"')
    return "\n".join(lines) + "\n"
