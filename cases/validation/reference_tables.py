"""Holding replays to the fully coupled references, from the
committed statistics alone (cases/validation/reference/*.csv).

The criterion (the ensemble's, after the replay's 0.3 K): at every output time, a replay's
mean and σ of the surface temperature lie no farther from the mean of the
coupled realisations than the farthest realisation lies from the mean of the
others, or within TOLERANCE_K of it, whichever is larger.  The percentiles
and the Wasserstein distance between the distributions are held to the same
kind of scale and reported beside it.

Reading: read_series; computing: wasserstein_1, ensemble_scale,
compare_replay, summarise; the tables and figures: reference.py.
"""
from __future__ import annotations

import csv
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cases.casedir import CaseError
from cases.validation.replay_tables import TOLERANCE_K

#: The quantities compared at every output time (columns of *.temperatures.csv).
QUANTITIES = ("mean_K", "sigma_K", "p5_K", "p25_K", "p50_K", "p75_K", "p95_K")
#: The criterion decides on these; the others are reported.
DECIDING = ("mean_K", "sigma_K")
#: Replay files: beta<A>_member<K>_<assignment>_w<W>.
REPLAY_NAME = re.compile(r"beta(?P<angle>[\d.]+)_member(?P<member>\d+)_(?P<variant>.+)")
REFERENCE_NAME = re.compile(r"beta(?P<angle>[\d.]+)_member(?P<member>\d+)")


@dataclass
class Series:
    """The committed statistics of one run: output times [min], each
    quantity of QUANTITIES [K] per time, histogram counts per time."""
    name: str
    t_min: np.ndarray
    stats: dict[str, np.ndarray]
    bin_low_K: np.ndarray           # lower bin edges [K]
    counts: np.ndarray              # (len(t_min), bins)

    @property
    def bin_width_K(self) -> float:
        return float(self.bin_low_K[1] - self.bin_low_K[0])

    def at(self, times: np.ndarray) -> "Series":
        """The rows at the given output times (each must be present)."""
        idx = [_index(self.t_min, t, self.name) for t in times]
        return Series(self.name, self.t_min[idx], {k: v[idx] for k, v in self.stats.items()},
                      self.bin_low_K, self.counts[idx])


def _index(times: np.ndarray, t: float, name: str) -> int:
    hit = np.flatnonzero(np.abs(times - t) < 1e-6)
    if hit.size != 1:
        raise CaseError(f"{name}: no output at t = {t:g} min")
    return int(hit[0])


def read_series(base: Path) -> Series:
    """``base``.temperatures.csv and ``base``.histogram.csv (same times)."""
    temps, hist = base.with_name(base.name + ".temperatures.csv"), \
        base.with_name(base.name + ".histogram.csv")
    for f in (temps, hist):
        if not f.is_file():
            raise CaseError(f"{f}: missing")
    with open(temps) as f:
        rows = list(csv.reader(f))
    header, body = rows[0], np.array(rows[1:], dtype=float).reshape(-1, len(rows[0]))
    missing = [q for q in ("t_min", *QUANTITIES) if q not in header]
    if missing:
        raise CaseError(f"{temps}: columns {missing} missing")
    stats = {q: body[:, header.index(q)] for q in QUANTITIES}
    with open(hist) as f:
        hrows = list(csv.reader(f))
    counts = np.array(hrows[1:], dtype=float).reshape(-1, len(hrows[0]))
    t_min = body[:, header.index("t_min")]
    if counts.shape[0] != t_min.size or np.any(np.abs(counts[:, 0] - t_min) > 1e-6):
        raise CaseError(f"{hist}: output times differ from {temps.name}")
    return Series(base.name, t_min, stats, np.array(hrows[0][2:], dtype=float), counts[:, 2:])


def wasserstein_1(counts_a: np.ndarray, counts_b: np.ndarray, bin_width: float) -> np.ndarray:
    """First Wasserstein distance [K] between histograms on the same bins,
    the mass of each bin at its centre: the integral of |F_a − F_b|.  Rows
    are output times (or a single histogram)."""
    a = np.atleast_2d(counts_a).astype(float)
    b = np.atleast_2d(counts_b).astype(float)
    Fa = np.cumsum(a, axis=1) / a.sum(axis=1, keepdims=True)
    Fb = np.cumsum(b, axis=1) / b.sum(axis=1, keepdims=True)
    return np.abs(Fa - Fb).sum(axis=1) * bin_width


def common_times(series: list[Series], after_min: float = 0.0) -> np.ndarray:
    """Output times present in every series, later than ``after_min``."""
    times = series[0].t_min
    for s in series[1:]:
        times = np.array([t for t in times if np.any(np.abs(s.t_min - t) < 1e-6)])
    return times[times > after_min + 1e-9]


@dataclass
class EnsembleScale:
    """The coupled realisations at the common times: their mean per
    quantity, and for each quantity the largest distance of one realisation
    from the mean of the others (the scale of the criterion); the pooled
    histogram and the largest Wasserstein distance of one realisation from
    the pool of the others."""
    t_min: np.ndarray
    mean: dict[str, np.ndarray]
    farthest: dict[str, np.ndarray]
    pooled_counts: np.ndarray
    farthest_w1_K: np.ndarray
    bin_width_K: float
    members: list[str]


def ensemble_scale(references: list[Series], times: np.ndarray) -> EnsembleScale:
    if len(references) < 2:
        raise CaseError(f"an ensemble needs at least 2 coupled realisations, got "
                        f"{[r.name for r in references]}")
    refs = [r.at(times) for r in references]
    width = refs[0].bin_width_K
    mean, farthest = {}, {}
    for q in QUANTITIES:
        R = np.array([r.stats[q] for r in refs])
        mean[q] = R.mean(axis=0)
        others = (R.sum(axis=0) - R) / (len(refs) - 1)
        farthest[q] = np.abs(R - others).max(axis=0)
    pooled = sum(r.counts for r in refs)
    w1 = np.array([wasserstein_1(r.counts, pooled - r.counts, width) for r in refs]).max(axis=0)
    return EnsembleScale(times, mean, farthest, pooled, w1, width, [r.name for r in refs])


@dataclass
class Comparison:
    """One replay against the ensemble at the common times: its distance
    from the ensemble mean per quantity and the allowed distance
    max(farthest realisation, TOLERANCE_K); its Wasserstein distance from
    the pooled realisations."""
    name: str
    t_min: np.ndarray
    deviation: dict[str, np.ndarray]
    allowed: dict[str, np.ndarray]
    w1_K: np.ndarray
    w1_allowed_K: np.ndarray

    def passes(self, quantities=DECIDING) -> bool:
        return all(np.all(self.deviation[q] <= self.allowed[q] + 1e-12) for q in quantities)

    def worst_excess(self, q: str) -> float:
        """Largest deviation beyond the allowed one over all times [K] (≤ 0: within)."""
        return float(np.max(self.deviation[q] - self.allowed[q]))


def compare_replay(replay: Series, scale: EnsembleScale) -> Comparison:
    rep = replay.at(scale.t_min)
    dev = {q: np.abs(rep.stats[q] - scale.mean[q]) for q in QUANTITIES}
    allowed = {q: np.maximum(scale.farthest[q], TOLERANCE_K) for q in QUANTITIES}
    w1 = wasserstein_1(rep.counts, scale.pooled_counts, scale.bin_width_K)
    return Comparison(replay.name, scale.t_min, dev, allowed, w1,
                      np.maximum(scale.farthest_w1_K, TOLERANCE_K))


def replay_ensemble(replays: list[Series], times: np.ndarray, name: str) -> Series:
    """The replays of several members averaged at each time (quantities
    averaged, histograms summed): the replay's own ensemble."""
    reps = [r.at(times) for r in replays]
    return Series(name, times, {q: np.mean([r.stats[q] for r in reps], axis=0)
                                for q in QUANTITIES},
                  reps[0].bin_low_K, sum(r.counts for r in reps))


def find_runs(data: Path) -> tuple[dict[str, list[Path]], dict[tuple[str, str], list[Path]]]:
    """The committed references by angle and the committed replays by
    (angle, variant), as base paths (without .temperatures.csv)."""
    refs: dict[str, list[Path]] = {}
    for f in sorted(data.glob("*.temperatures.csv")):
        m = REFERENCE_NAME.fullmatch(f.name.split(".temperatures")[0])
        if m:
            refs.setdefault(m["angle"], []).append(f.with_name(m.group(0)))
    replays: dict[tuple[str, str], list[Path]] = {}
    for f in sorted((data / "replay").glob("*.temperatures.csv")):
        m = REPLAY_NAME.fullmatch(f.name.split(".temperatures")[0])
        if m:
            replays.setdefault((m["angle"], m["variant"]), []).append(f.with_name(m.group(0)))
    return refs, replays


def member_of(name: str) -> str:
    m = REFERENCE_NAME.match(name)
    return m["member"] if m else ""


def summarise(data: Path, until_min: float | None = None) -> list[dict]:
    """Every committed replay variant against the references of its angle,
    up to the last time all of them reached (or up to ``until_min``, with the
    references that reached it).  One row per
    (angle, variant): the worst deviation and the worst excess over the
    allowed one of each deciding quantity over members and times, the
    largest Wasserstein distance, whether it passes."""
    refs, replays = find_runs(data)
    rows = []
    for (angle, variant), bases in sorted(replays.items(), key=lambda kv: (float(kv[0][0]), kv[0][1])):
        references = [read_series(b) for b in refs.get(angle, [])]
        if until_min is not None:       # only the realisations that got there
            references = [r for r in references if r.t_min[-1] >= until_min - 1e-9]
        if len(references) < 2:
            continue
        reps = [read_series(b) for b in bases]
        members = {member_of(r.name) for r in references}
        reps = [r for r in reps if member_of(r.name) in members]
        if not reps:
            continue
        times = common_times(references + reps)
        if until_min is not None:
            times = times[times <= until_min + 1e-9]
        if times.size == 0:
            continue
        scale = ensemble_scale(references, times)
        comps = [compare_replay(r, scale) for r in reps]
        comps.append(compare_replay(replay_ensemble(reps, times, "replays' mean"), scale))
        row = {"angle": float(angle), "variant": variant, "replays": len(reps),
               "references": len(references), "last_t_min": float(times[-1]),
               "times": int(times.size)}
        for q in QUANTITIES:
            row[f"{q}_worst"] = max(float(c.deviation[q].max()) for c in comps[:-1])
            row[f"{q}_excess"] = max(c.worst_excess(q) for c in comps[:-1])
            row[f"{q}_scale"] = float(scale.farthest[q].max())
            row[f"{q}_of_mean"] = float(comps[-1].deviation[q].max())
        row["w1_worst_K"] = max(float(c.w1_K.max()) for c in comps[:-1])
        row["w1_scale_K"] = float(scale.farthest_w1_K.max())
        row["passes"] = all(c.passes() for c in comps[:-1])
        rows.append(row)
    return rows


def density(series: list[Series], t_min: float, bin_width: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Probability density [1/K] of the pooled histograms at one output time,
    on bins of ``bin_width`` (a multiple of the committed bins): (centres, density)."""
    width = series[0].bin_width_K
    factor = int(round(bin_width / width))
    if factor < 1 or abs(factor * width - bin_width) > 1e-9:
        raise CaseError(f"bin width must be a multiple of {width:g} K, got {bin_width:g}")
    counts = sum(s.counts[_index(s.t_min, t_min, s.name)] for s in series)
    n = counts.size // factor * factor
    coarse = counts[:n].reshape(-1, factor).sum(axis=1)
    low = series[0].bin_low_K[:n:factor]
    used = np.flatnonzero(coarse)
    keep = slice(max(used[0] - 1, 0), used[-1] + 2)       # the occupied range and one bin each side
    return (low + bin_width / 2)[keep], (coarse / (coarse.sum() * bin_width))[keep]


def peak_count(series: list[Series], t_min: float, bin_width: float = 0.5) -> int:
    """Peaks of the pooled density (postprocess.temperatures.count_peaks): 2 is bimodal."""
    from postprocess.temperatures import count_peaks
    return count_peaks(density(series, t_min, bin_width)[1])


def summarise_single(data: Path, after_min: float, until_min: float | None = None) -> list[dict]:
    """Beyond the times that at least two realisations reach: each replay
    against its own reference alone, at their common output times in
    (after_min, until_min], allowed TOLERANCE_K (one realisation has no
    spread of its own to measure).  One row per (angle, variant, member)."""
    refs, replays = find_runs(data)
    own = {(a, member_of(b.name)): b for a, bases in refs.items() for b in bases}
    rows = []
    for (angle, variant), bases in sorted(replays.items(), key=lambda kv: (float(kv[0][0]), kv[0][1])):
        for base in bases:
            member = REPLAY_NAME.fullmatch(base.name)["member"]
            if (angle, member) not in own:
                continue
            ref, rep = read_series(own[(angle, member)]), read_series(base)
            times = common_times([ref, rep], after_min)
            if until_min is not None:
                times = times[times <= until_min + 1e-9]
            if times.size == 0:
                continue
            r, p = ref.at(times), rep.at(times)
            row = {"angle": float(angle), "variant": variant, "member": int(member),
                   "first_t_min": float(times[0]), "last_t_min": float(times[-1]),
                   "times": int(times.size)}
            for q in QUANTITIES:
                dev = np.abs(p.stats[q] - r.stats[q])
                row[f"{q}_worst"] = float(dev.max())
                row[f"{q}_excess"] = float(dev.max() - TOLERANCE_K)
            row["w1_worst_K"] = float(wasserstein_1(p.counts, r.counts, r.bin_width_K).max())
            row["passes"] = all(row[f"{q}_excess"] <= 1e-12 for q in DECIDING)
            rows.append(row)
    return rows


def spread_rows(data: dict[str, Path], angles: list[float], times: list[float],
                paper_sigma: dict[tuple[str, float], float],
                study_sigma: dict[tuple[str, str, float], tuple[float, int]] | None = None,
                bin_width: float = 0.5) -> list[dict]:
    """Issue #30's spread test: per angle, time and mechanics (``data``: the
    committed references' directory of each variant), the coupled
    references' σ (mean, least and largest over the realisations that reach
    that time) and the peak count of their pooled distribution, the study's
    σ and peak count where given (``study_sigma[(mechanics, angle, t)]``), the
    paper's σ (``paper_sigma[(angle, t)]``); and, for every mechanics but the
    first, the share of the first's gap to the paper it closes,
    (σ - σ_first) / (σ_paper - σ_first), from the references where both
    have them, else from the studies."""
    study_sigma = study_sigma or {}
    rows = []
    for angle in angles:
        key = f"{angle:g}"
        by_mech = {m: [read_series(b) for b in find_runs(d)[0].get(key, [])] for m, d in data.items()}
        for t in times:
            first = None
            for mech, refs in by_mech.items():
                have = [r for r in refs if np.any(np.abs(r.t_min - t) < 1e-6)]
                sig = [float(r.stats["sigma_K"][_index(r.t_min, t, r.name)]) for r in have]
                row = {"angle": angle, "t_min": t, "mechanics": mech, "references": len(have),
                       "ref_sigma_K": float(np.mean(sig)) if sig else float("nan"),
                       "ref_sigma_min_K": min(sig) if sig else float("nan"),
                       "ref_sigma_max_K": max(sig) if sig else float("nan"),
                       "ref_peaks": peak_count(have, t, bin_width) if have else 0,
                       "study_sigma_K": float("nan"), "study_peaks": 0,
                       "paper_sigma_K": paper_sigma.get((key, t), float("nan")),
                       "gap_closed": float("nan")}
                if (mech, key, t) in study_sigma:
                    row["study_sigma_K"], row["study_peaks"] = study_sigma[(mech, key, t)]
                if first is None:
                    first = row
                else:
                    for col in ("ref_sigma_K", "study_sigma_K"):
                        base, own, target = first[col], row[col], row["paper_sigma_K"]
                        if np.isfinite(base) and np.isfinite(own) and np.isfinite(target) \
                                and abs(target - base) > 1e-9:
                            row["gap_closed"] = (own - base) / (target - base)
                            break
                rows.append(row)
    return rows

