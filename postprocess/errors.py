"""The project's one exception base class."""
from __future__ import annotations


class HearthError(Exception):
    """Every error of the project that a command line reports as one line:
    a file that cannot be read as what it should be, a parameter out of range,
    a run directory of the wrong kind.  The message names the file, and where
    it applies the key or column and the value."""


def did_you_mean(word: str, known, list_known: bool = False) -> str:
    """`` (did you mean 'X'?)`` with the known name nearest ``word``; without
    one, `` (known: A, B, ...)`` if ``list_known``, else nothing.  For the
    message of an unknown key or name."""
    import difflib
    known = list(known)
    near = difflib.get_close_matches(str(word), known, n=1)
    if near:
        return f" (did you mean '{near[0]}'?)"
    return f" (known: {', '.join(known)})" if list_known else ""


def table_number(where: str, table: dict, key: str, lo: float, hi: float, unit: str,
                 error: type = HearthError, closed: bool = False,
                 required: bool = True) -> float | None:
    """``table[key]`` (a TOML table, say) as a float within (lo, hi), or
    [lo, hi] if ``closed``; otherwise ``error`` naming ``where``, the key, the
    range with its unit and the value.  Absent: None, or the error if
    ``required``."""
    bounds = f"[{lo:g}, {hi:g}]" if closed else f"({lo:g}, {hi:g})"
    if key not in table:
        if required:
            raise error(f"{where}: '{key}' is missing ({unit}, in {bounds})")
        return None
    v = table[key]
    inside = (lo <= v <= hi if closed else lo < v < hi) \
        if isinstance(v, int | float) and not isinstance(v, bool) else False
    if not inside:
        raise error(f"{where}: {key} must be a number in {bounds} {unit}, got {v!r}")
    return float(v)


#: Exit status of a command line stopped by a HearthError or an unreadable
#: file (argparse's usage errors keep their own, 2).
EXIT_ERROR = 1


def one_line(exc: BaseException) -> str:
    """A HearthError's message, or an OSError's file and reason, on one line."""
    if isinstance(exc, OSError) and exc.filename is not None:
        return f"{exc.filename}: {exc.strerror or exc}"
    return " ".join(str(exc).splitlines()) or type(exc).__name__


def report(prog: str, exc: BaseException | str) -> int:
    """Print ``PROG: error: MESSAGE`` to stderr; the exit status to return."""
    import sys
    print(f"{prog}: error: {one_line(exc)}", file=sys.stderr)
    return EXIT_ERROR


def command_line(prog: str, main, argv: list[str] | None = None) -> int:
    """``main(argv)``, with a HearthError or an unreadable file reported as one
    line (:func:`report`)."""
    try:
        return main(argv)
    except (HearthError, OSError) as exc:
        return report(prog, exc)
