"""python -m geometry --angle DEG --out DIR [--param value ...] [--png FILE]"""
from __future__ import annotations

import argparse
import json
from dataclasses import fields

from geometry.build import build_rig
from geometry.rig import ROTATIONS, RigParameters
from postprocess.errors import HearthError, report

UNITS = {"blade_angle": "deg", "blade_count": "-", "arm_count": "-", "inclination": "-",
         "rotation": "-"}
HELP = {
    "floor_diameter": "floor diameter d_f", "shaft_diameter": "shaft diameter d_s",
    "blade_length": "blade length L, end to end", "blade_thickness": "blade thickness B",
    "blade_spacing": "blade spacing s (centre to centre)",
    "wall_spacing": "spacing t (shaft surface to inner blade centre, outer centre to wall)",
    "blade_count": "number of blades per arm", "arm_count": "rabble arms, evenly spaced",
    "blade_height": "blade height (assumed)",
    "blade_clearance": "gap between blade and floor (assumed)",
    "wall_height": "outer wall height (assumed)",
    "zone_heights": "upper limits of outer-wall zones 1..3 (assumed)",
    "shaft_height": "shaft height (assumed)",
    "inclination": "inward: trailing blade end is the inner end; or outward",
    "rotation": "the arm's sense seen from above: clockwise or counterclockwise (the mirror image)",
    "chordal_tolerance": "max distance of a facet from the curved surface",
    "discharge_gap": "width of a fed floor's opening, at the shaft (inward) or the rim "
                     "(outward); 0: the batch floor",
    "feed_size": "a fed floor's charge region: radial and tangential extent (assumed)",
    "outlet_depth": "a fed floor's outlet, this far below the floor (assumed)",
}


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="python -m geometry",
        description="Write the rig's STL meshes (metres) and geometry.json "
                    "(defaults: conventions.md section 1).")
    ap.add_argument("--angle", type=float, required=True,
                    help="blade angle beta [deg] in [0, 90]: 0 tangential, 90 radial")
    ap.add_argument("--out", required=True, help="output directory")
    ap.add_argument("--png", help="also render the top view to this PNG file")
    defaults = RigParameters()
    for f in fields(RigParameters):
        if f.name == "blade_angle":
            continue
        unit = UNITS.get(f.name, "m")
        default = getattr(defaults, f.name)
        kw = dict(dest=f.name, default=default,
                  help=f"{HELP[f.name]} [{unit}] (default: {default})")
        if f.name == "zone_heights":
            kw.update(type=float, nargs=3)
        elif f.name in ("blade_count", "arm_count"):
            kw.update(type=int)
        elif f.name == "inclination":
            kw.update(choices=["inward", "outward"])
        elif f.name == "rotation":
            kw.update(choices=list(ROTATIONS))
        else:
            kw.update(type=float)
        ap.add_argument("--" + f.name.replace("_", "-"), **kw)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    values = {f.name: getattr(args, f.name) for f in fields(RigParameters) if f.name != "blade_angle"}
    values["zone_heights"] = tuple(values["zone_heights"])
    try:
        rig = RigParameters(blade_angle=args.angle, **values)
        meta = build_rig(rig, args.out)
    except HearthError as exc:
        return report("python -m geometry", f"{exc}; no files written")
    if args.png:
        from geometry.render import render_top_view
        render_top_view(args.out, args.png)
    print(json.dumps({"out": args.out, **meta["derived"], "seconds": meta["seconds"]}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
