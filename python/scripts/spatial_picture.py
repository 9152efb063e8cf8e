"""Draws docs/voronoi.png for the Python guide: tingrow.Voronoi of 60 points (a 5 x 5 grid,
whose cells are exactly cocircular, and 35 random points) drawn by scipy's own
``voronoi_plot_2d``, with tingrow.ConvexHull's edges over it. Run:
``.venv/bin/python python/scripts/spatial_picture.py``."""

import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import scipy.spatial  # noqa: E402

import tingrow  # noqa: E402

OUT = pathlib.Path(__file__).resolve().parents[2] / "docs" / "voronoi.png"

grid = np.array([(x, y) for x in range(5) for y in range(5)], dtype=float) * 0.1 + 0.3
rng = np.random.default_rng(7)
points = np.r_[grid, rng.random((35, 2))]
vor = tingrow.Voronoi(points)
hull = tingrow.ConvexHull(points)
fig, ax = plt.subplots(figsize=(5, 5), dpi=100)
scipy.spatial.voronoi_plot_2d(vor, ax=ax, show_vertices=True, line_colors="tab:blue", point_size=6)
for a, b in hull.simplices:
    ax.plot(*points[[a, b]].T, color="tab:red", lw=1.5)
ax.set_xlim(-0.1, 1.1)
ax.set_ylim(-0.1, 1.1)
ax.set_aspect("equal")
ax.set_title(f"tingrow.Voronoi: {len(vor.vertices)} vertices (grid cells merged)\n"
             f"tingrow.ConvexHull: {len(hull.vertices)} corners (red)", fontsize=9)
fig.tight_layout()
fig.savefig(OUT)
print(OUT, OUT.stat().st_size, "bytes")
