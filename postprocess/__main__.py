"""python -m postprocess <command> ...  (run `python -m postprocess -h`)"""
from __future__ import annotations

import argparse

from postprocess import (
    camera,
    continuous,
    heat_loss,
    layers,
    ledger,
    radiometry,
    report,
    rfsa,
    study,
    temperatures,
    thermogram,
)
from postprocess.errors import HearthError
from postprocess.errors import report as report_error

CAMERA_HELP = ("[m] pinhole camera this high on the rotation axis (default: straight top view); "
               "the paper does not state where its camera is")


def parse_resolution(text: str) -> tuple[int, int]:
    """'640x512' -> (640, 512)."""
    try:
        nx, ny = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--resolution must be COLUMNSxROWS, e.g. 640x512, "
                                         f"got {text!r}") from None
    if not (1 <= nx <= 8192 and 1 <= ny <= 8192):
        raise argparse.ArgumentTypeError(f"--resolution must be 1..8192 pixels each way, got {text!r}")
    return nx, ny


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m postprocess", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("temperatures", help="mean/volume-mean/min/max/sigma over time -> CSV")
    p.add_argument("run")
    p.add_argument("--out")
    p.set_defaults(func=lambda a: temperatures.temperatures_csv(a.run, a.out))
    p = sub.add_parser("mean-temperature", help="mean surface temperature vs time of runs (Fig. 9)")
    p.add_argument("runs", nargs="+")
    p.add_argument("--out")
    p.set_defaults(func=lambda a: temperatures.mean_temperature_figure(a.runs, a.out))
    p = sub.add_parser("distributions", help="temperature frequency distributions (Fig. 12)")
    p.add_argument("runs", nargs="+")
    p.add_argument("--times", type=float, nargs="+", default=temperatures.DEFAULT_TIMES, help="[min]")
    p.add_argument("--bin-width", type=float, default=0.25, help="[K]")
    p.add_argument("--facing", action="store_true",
                   help="the camera-facing (upward) hemispheres' temperature (runs with --cells)")
    p.add_argument("--out")
    p.set_defaults(func=lambda a: temperatures.distributions_figure(
        a.runs, a.times, a.bin_width, a.out, a.facing))
    p = sub.add_parser("rfsa", help="RFSA over time of a run, at opening 0 and --opening-radius")
    p.add_argument("run")
    p.add_argument("--opening-radius", type=float, default=0.002, help="[m]")
    p.add_argument("--pixel", type=float, default=5e-4, help="[m]")
    p.add_argument("--last-revolutions", type=float, default=5.0)
    p.add_argument("--camera-height", type=float, help=CAMERA_HELP)
    p.add_argument("--out")
    p.set_defaults(func=lambda a: rfsa.rfsa_csv(
        a.run, a.opening_radius, a.pixel, a.last_revolutions, a.camera_height, a.out))
    p = sub.add_parser("rfsa-table", help="steady-state RFSA of a sweep vs Table A2 (Fig. 4)")
    p.add_argument("sweep")
    p.add_argument("--opening-radius", type=float, default=0.002, help="[m]")
    p.add_argument("--last-revolutions", type=float, default=5.0)
    p.add_argument("--camera-height", type=float, help=CAMERA_HELP)
    p.add_argument("--out")
    p.set_defaults(func=lambda a: rfsa.rfsa_table(
        a.sweep, a.opening_radius, a.last_revolutions, a.camera_height, a.out))
    p = sub.add_parser("study-table", help="T and sigma per angle/mode at 10/15/30/100 min "
                                          "vs the paper (make study)")
    p.add_argument("study", help="directory of the study's case directories")
    p.add_argument("--out")
    p.set_defaults(func=lambda a: study.study_table(a.study, a.out))
    p = sub.add_parser("heat-loss", help="alpha*A per angle from eq. 13 (default: Table A2)")
    p.add_argument("--table", default=str(heat_loss.TABLE_A2),
                   help="CSV with angle_deg, rfsa_percent, final_temperature_adiabatic_K")
    p.set_defaults(func=lambda a: heat_loss.print_heat_loss_table(a.table))
    p = sub.add_parser("energy", help="energy balance of a run from its ledger")
    p.add_argument("run")
    p.set_defaults(func=lambda a: ledger.print_energy_balance(a.run))
    p = sub.add_parser("mechanism", help="H_g vs H_c share and particle-particle weight (section 4.2)")
    p.add_argument("run")
    p.add_argument("--compare", help="a run with another switch, e.g. --pp off")
    p.set_defaults(func=lambda a: ledger.print_mechanism(a.run, a.compare))
    p = sub.add_parser("topview", help="top view coloured by surface temperature (Fig. 5/6)")
    p.add_argument("run")
    p.add_argument("--time", type=float, help="[min]")
    p.add_argument("--out")
    p.add_argument("--facing", action="store_true",
                   help="coloured by the camera-facing (upward) hemispheres (runs with --cells)")
    p.set_defaults(func=lambda a: temperatures.topview_figure(a.run, a.time, a.out, a.facing))
    p = sub.add_parser("parity", help="simulated vs measured temperature (Fig. 10)")
    p.add_argument("run")
    p.add_argument("measured", help="CSV time_s,temperature_K")
    p.add_argument("--out")
    p.set_defaults(func=lambda a: temperatures.parity_figure(a.run, a.measured, a.out))
    p = sub.add_parser("compare", help="measured probe curves against runs, probe by probe "
                                       "(camera points, thermocouple volumes): bias, RMSE, "
                                       "largest deviation, curves and parity")
    p.add_argument("runs", nargs="+")
    p.add_argument("--measured", required=True,
                   help="CSV: t_min or t_s, then PROBE_K or PROBE_degC per probe")
    p.add_argument("--probes", help="probes file (TOML, postprocess/probes.py; default: the "
                                    "first run's own probes.toml, from cases.run --probes or a "
                                    "case file's [[probes]])")
    p.add_argument("--arm-angle", type=float, default=0.0,
                   help="the arm's angle of the camera frames [deg from +x at t = 0]")
    p.add_argument("--arm-tolerance", type=float,
                   help="frames with the arm within this many deg (default: thermogram's)")
    p.add_argument("--out", help="directory (default: the first run's compare/)")

    def _compare(a):
        from postprocess.compare import compare
        return compare(a.runs, a.measured, a.probes, a.arm_angle, a.arm_tolerance, a.out)
    p.set_defaults(func=_compare)
    p = sub.add_parser("subcycling", help="compare thermal sub-cycling intervals of one run")
    p.add_argument("run")
    p.set_defaults(func=lambda a: temperatures.subcycling_table(a.run))
    p = sub.add_parser("against", help="runs minus a reference run at chosen minutes: mean, "
                                       "sigma, camera-facing mean, camera P1-P8")
    p.add_argument("reference")
    p.add_argument("runs", nargs="+")
    p.add_argument("--times", type=float, nargs="+", default=temperatures.DEFAULT_TIMES,
                   help="[min], each a dump of every run (default: the paper's)")
    p.add_argument("--out", help="CSV (default: against_<reference>.csv beside the first run)")
    p.set_defaults(func=lambda a: temperatures.runs_against(a.reference, a.runs, a.times, a.out))
    p = sub.add_parser("subcycling-cells", help="compare thermal sub-cycling intervals of "
                                                "orientation-resolved particles (one run with "
                                                "cases/subcycling_cells.in)")
    p.add_argument("run")
    p.set_defaults(func=lambda a: temperatures.subcycling_cells_table(a.run))
    p = sub.add_parser("thermogram", help="synthetic infrared camera: thermograms and the "
                                          "paper's P1-P8 evaluation (Fig. 6, 10)")
    p.add_argument("run")
    p.add_argument("--times", type=float, nargs="+", default=temperatures.DEFAULT_TIMES,
                   help="[min] images at the evaluated frames nearest these times")
    p.add_argument("--camera-height", type=float, default=camera.CAMERA_HEIGHT,
                   help="[m] above the floor, on the axis")
    p.add_argument("--resolution", type=parse_resolution, default=camera.CAMERA_RESOLUTION,
                   help="COLUMNSxROWS (default %(default)s)")
    p.add_argument("--emissivity", type=float, default=radiometry.POM_EMISSIVITY,
                   help="camera setting (default: POM's, %(default)s)")
    p.add_argument("--reflected-temperature", type=float, default=radiometry.REFLECTED_TEMPERATURE,
                   help="[K] (default %(default)s)")
    p.add_argument("--metal-emissivity", type=float, default=thermogram.METAL_EMISSIVITY,
                   help="true emissivity of floor, blades, shaft, wall (default %(default)s: "
                        "assumed blackened)")
    p.add_argument("--arm-angle", type=float, default=0.0,
                   help="[deg] evaluate the frames with the arm here (0: its position at t = 0)")
    p.add_argument("--arm-tolerance", type=float, default=thermogram.ARM_TOLERANCE_DEG,
                   help="[deg] how far from --arm-angle a frame's arm may be")
    p.add_argument("--animation", action="store_true", help="also thermogram.gif of the image frames")
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--out", help="default RUN/thermogram")
    p.set_defaults(func=lambda a: thermogram.thermogram_of_run(
        a.run, a.times, a.camera_height, a.resolution, a.emissivity, a.reflected_temperature,
        a.metal_emissivity, a.arm_angle, a.arm_tolerance, a.animation, a.quiet, a.out))
    p = sub.add_parser("camera-figures", help="camera curves and parity of several runs "
                                              "(after thermogram) with the paper's differences")
    p.add_argument("runs", nargs="+")
    p.add_argument("--out", required=True, help="directory of the figures and camera_deviation.csv")
    p.set_defaults(func=lambda a: thermogram.camera_figures(a.runs, a.out))
    p = sub.add_parser("layers", help="multilayer bed: heating per layer and seen from above")
    p.add_argument("run")
    p.add_argument("--layers", type=int, help="layers to tell apart (default: the run's)")
    p.add_argument("--out", help="default RUN/layers.csv")
    p.set_defaults(func=lambda a: layers.layers_csv(a.run, a.layers, a.out))
    p = sub.add_parser("layers-figure", help="the layer curves of several runs (after layers)")
    p.add_argument("runs", nargs="+")
    p.add_argument("--out", required=True, help="the figure (.png); its data beside it (.csv)")
    p.add_argument("--columns", type=int, default=2, help="panels per row")
    p.set_defaults(func=lambda a: layers.layers_figure(a.runs, a.out, a.columns))
    p = sub.add_parser("layers-table", help="the multilayer table of several runs (after layers)")
    p.add_argument("runs", nargs="+")
    p.add_argument("--out", help="the CSV (default: multilayer_table.csv beside the first run)")
    p.set_defaults(func=lambda a: layers.layers_table(a.runs, a.out))
    p = sub.add_parser("layers-against", help="layered runs minus a coupled reference (mean, "
                                              "sigma, top view, bottom and top band)")
    p.add_argument("coupled", help="the coupled run (after layers)")
    p.add_argument("runs", nargs="+", help="replayed runs of the same bed (after layers)")
    p.add_argument("--times", type=float, nargs="+", default=list(layers.AGAINST_TIMES_MIN),
                   help="minutes (default: %(default)s)")
    p.add_argument("--out", help="the CSV (default: layers_against_coupled.csv beside the "
                                 "coupled run)")
    p.set_defaults(func=lambda a: layers.layers_against(a.coupled, a.runs, a.out, a.times))
    p = sub.add_parser("continuous", help="fed floor: hold-up, residence times, discharge "
                                          "temperatures, heat duty, Little's law")
    p.add_argument("run")
    p.add_argument("--from-min", type=float,
                   help="start of the steady window [min] (default: half the run)")
    p.add_argument("--bin-seconds", type=float, default=5.0, help="residence histogram bins [s]")
    p.set_defaults(func=lambda a: continuous.continuous_of_run(a.run, a.from_min, a.bin_seconds))
    p = sub.add_parser("continuous-table", help="the continuous.csv of several fed runs and "
                                                "their figure (hold-up, residence, discharge T)")
    p.add_argument("runs", nargs="+")
    p.add_argument("--out", required=True,
                   help="the table (.csv); the figure beside it (STEM_figure.png)")
    p.add_argument("--bin-seconds", type=float, default=5.0, help="residence time bins [s]")
    p.add_argument("--bin-kelvin", type=float, default=0.5, help="discharge temperature bins [K]")
    p.set_defaults(func=lambda a: continuous.continuous_table(
        a.runs, a.out, a.bin_seconds, a.bin_kelvin))
    p = sub.add_parser("report", help="all CSVs, figures and summary.txt of one run")
    p.add_argument("run")
    p.set_defaults(func=lambda a: report.report(a.run))
    return ap


def main(argv=None) -> int:
    a = parser().parse_args(argv)
    try:
        a.func(a)
    except (HearthError, OSError) as exc:
        return report_error(f"python -m postprocess {a.command}", exc)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
