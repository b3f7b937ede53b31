"""Render the mid-width slice (xz-plane) of a VTU time series written by the `vtu_cycle`
example: fibre stretch (top) and kinetic energy density (bottom) at three times of the cycle.

    python crates/continuum/examples/render_vtu_slice.py out/ch5_vtu docs/img/ch5_vtu_midplane.png

Needs numpy and matplotlib (tests/python/requirements.txt).
"""
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402


def read_vtu(path):
    root = ET.parse(path).getroot()
    piece = root.find("UnstructuredGrid/Piece")
    arr = lambda el: np.array(el.text.split(), dtype=float)  # noqa: E731
    pts = arr(piece.find("Points/DataArray")).reshape(-1, 3)
    conn = arr(piece.find("Cells/DataArray[@Name='connectivity']")).astype(int).reshape(-1, 8)
    point = {d.get("Name"): arr(d) for d in piece.find("PointData")}
    cell = {d.get("Name"): arr(d) for d in piece.find("CellData")}
    return pts, conn, point, cell


def main(series_dir, png):
    series_dir = Path(series_dir)
    pvd = ET.parse(series_dir / "cycle.pvd").getroot()
    frames = [(float(d.get("timestep")), d.get("file")) for d in pvd.iter("DataSet")]
    # Longest length (0.125 s), mid-shortening (0.25 s), shortest length (0.375 s).
    picks = [min(frames, key=lambda f: abs(f[0] - t)) for t in (0.125, 0.25, 0.375)]
    fig, axes = plt.subplots(2, 3, figsize=(13, 5.2), constrained_layout=True)
    data = [read_vtu(series_dir / f) for _, f in picks]
    # The layer of cells whose centroid is nearest the mid-width (y) of the body.
    pts0, conn0, _, _ = data[0]
    yc = pts0[conn0].mean(axis=1)[:, 1]
    ymid = 0.5 * (pts0[:, 1].min() + pts0[:, 1].max())
    # (the layer just below the middle: with an even number of layers two are equally near).
    tol = 0.02 * (pts0[:, 1].max() - pts0[:, 1].min())
    below = yc <= ymid + tol
    dist = np.abs(yc - ymid)
    layer = below & (dist <= dist[below].min() + tol)
    lam_all = np.concatenate([c["fibre_stretch"][layer & (c["region"] == 0)] for _, _, _, c in data])
    ke_all = np.concatenate([p["kinetic_energy_density"] for _, _, p, _ in data])
    for k, ((t, _), (pts, conn, point, cell)) in enumerate(zip(picks, data)):
        quads = conn[layer][:, [0, 1, 5, 4]]
        polys = pts[quads][:, :, [0, 2]]
        for row, (vals, label, vmin, vmax, cmap) in enumerate(
            [
                (cell["fibre_stretch"][layer], "fibre stretch (muscle)", lam_all.min(), lam_all.max(), "viridis"),
                (point["kinetic_energy_density"][conn[layer]].mean(axis=1), "kinetic energy density (J/m$^3$)", 0.0, ke_all.max(), "magma"),
            ]
        ):
            ax = axes[row, k]
            v = vals.copy()
            if row == 0:
                v = np.where(cell["region"][layer] == 0, v, np.nan)
            pc = PolyCollection(polys, array=v, cmap=cmap, edgecolors="0.6", linewidths=0.2)
            pc.set_clim(vmin, vmax)
            pc.cmap.set_bad("0.85")
            ax.add_collection(pc)
            ax.autoscale_view()
            ax.set_aspect("equal")
            ax.set_xlabel("x (m)")
            if k == 0:
                ax.set_ylabel("z (m)")
            a = cell["activation"][layer].max()
            ax.set_title(f"t = {t:.2f} s, activation {a:.2f}", fontsize=9)
            if k == 2:
                fig.colorbar(pc, ax=ax, label=label, shrink=0.8)
    fig.suptitle(f"Mid-width slice of one Chapter 5 cycle from rest ({series_dir.name}); aponeuroses grey in the stretch row")
    fig.savefig(png, dpi=110)
    print(f"wrote {png}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
