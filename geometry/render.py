"""Top view of the rig (pyvista, off-screen) to check the arrangement at a glance."""
from __future__ import annotations

from pathlib import Path

PART_COLOURS = {"floor": "#b0b0b0", "shaft": "#4a4a4a", "blades": "#1f4e9c"}
ZONE_COLOURS = ["#d62728", "#ff7f0e", "#bcbd22", "#2ca02c"]


def render_top_view(directory: str | Path, png: str | Path, size: int = 900) -> Path:
    """Render the STL set in ``directory`` seen from +z into ``png``."""
    import pyvista as pv

    d = Path(directory)
    plotter = pv.Plotter(off_screen=True, window_size=(size, size))
    plotter.set_background("white")
    import numpy as np

    plotter.add_mesh(pv.read(d / "floor.stl"), color=PART_COLOURS["floor"])
    plotter.add_mesh(pv.read(d / "blades.stl"), color=PART_COLOURS["blades"])
    # Cylinders are edge-on from above: draw the shaft as a disc and the
    # outer wall as a ring at their radii, taken from the STL files.
    shaft = pv.read(d / "shaft.stl")
    r_shaft = float(np.hypot(shaft.points[:, 0], shaft.points[:, 1]).max())
    plotter.add_mesh(pv.Disc(center=(0, 0, shaft.bounds[5]), inner=0, outer=r_shaft, c_res=90),
                     color=PART_COLOURS["shaft"])
    zones = sorted(d.glob("wall_zone*.stl"))
    wall = pv.read(zones[0])
    r_wall = float(np.hypot(wall.points[:, 0], wall.points[:, 1]).min())
    plotter.add_mesh(pv.Disc(center=(0, 0, 0.001), inner=r_wall, outer=1.03 * r_wall, c_res=180),
                     color=ZONE_COLOURS[0])
    plotter.add_arrows(pv.pyvista_ndarray([[0.0, 0.0, 0.2]]), pv.pyvista_ndarray([[0.1, 0.0, 0.0]]),
                       color="black")
    plotter.view_xy()
    plotter.enable_parallel_projection()
    plotter.add_text("top view; arm along +x (arrow), turning clockwise", font_size=10,
                     color="black")
    png = Path(png)
    png.parent.mkdir(parents=True, exist_ok=True)
    plotter.screenshot(str(png))
    plotter.close()
    return png
