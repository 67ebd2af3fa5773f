#!/usr/bin/python3
"""Draw one particle snapshot of a dpm output file (thesis Fig 4.1 style).

    tools/plot_snapshot.py OUT.h5 [--time T|last] [--color-by layer|species|speed]
                           [-o fig.png] [--layers N] [--dpi DPI]

The snapshot nearest to T (seconds) is drawn; `last` (the default) takes the
last snapshot written. Particles are drawn as discs of their true size in data
coordinates with the box walls around them.

  2-D runs: the x-y plane as simulated (gravity along -y).
  3-D runs: a front view, i.e. the x-y projection seen from +z (z towards the
            viewer); discs are drawn back to front, so nearer particles hide
            those behind them.

Colour modes:
  layer    horizontal bands by each particle's INITIAL height (snapshot 0,
           matched by particle id), alternating two colours (--layers bands);
           particles that entered after t = 0 (runs with particle feeds) grey
  species  one colour per species, legend from /species/name
  speed    |v| with a colour bar

Exit codes: 0 success, 2 bad input (missing file, not dpm output, time
outside the run, bad option), 1 anything unexpected.
"""
import argparse
import os

# Let a running (or killed) simulation's file be read: dpm keeps it open for
# writing, and HDF5's file locking would otherwise refuse a second opener.
os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")

import numpy as np  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from dpm_output import (ToolError, decode, open_dpm, pick_snapshot, run_tool, save_figure,  # noqa: E402
                        snapshot_particles)
from draw_particles import draw_particles, layer_colours  # noqa: E402

PROG = "plot_snapshot.py"
REQUIRED = ("snapshots/count", "snapshots/time", "particles/position", "particles/velocity",
            "particles/radius", "particles/species", "particles/id", "species/name")


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("file", help="dpm output file OUT/<scene-name>.h5")
    ap.add_argument("--time", default="last", help="time in s of the snapshot to draw (nearest is taken), or 'last'")
    ap.add_argument("--color-by", "--colour-by", dest="color_by", default="layer",
                    choices=("layer", "species", "speed"), help="colouring (default: layer)")
    ap.add_argument("-o", "--output", default=None, help="PNG to write (default: <file stem>_t<time>.png)")
    ap.add_argument("--layers", type=int, default=6, help="number of coloured layers for --color-by layer (default 6)")
    ap.add_argument("--dpi", type=int, default=150, help="resolution of the PNG (default 150)")
    args = ap.parse_args(argv)
    if args.layers < 1:
        ap.error("--layers must be at least 1")
    if args.dpi < 10:
        ap.error("--dpi must be at least 10")

    with open_dpm(args.file, REQUIRED) as f:
        count = int(np.asarray(f["snapshots/count"]).reshape(-1)[0])
        if count <= 0:
            raise ToolError(f"{args.file}: holds no snapshot yet (snapshots/count = 0)")
        cap = f["snapshots/time"].shape[0]
        count = min(count, cap)
        times = np.asarray(f["snapshots/time"][:count], dtype=float)
        k = pick_snapshot(times, args.time, args.file)
        dim = int(f.attrs["dimension"]) if "dimension" in f.attrs else f["particles/position"].shape[2]
        domain = np.asarray(f.attrs["domain"], dtype=float) if "domain" in f.attrs else None
        scene = decode(f.attrs["scene_name"]) if "scene_name" in f.attrs else os.path.basename(args.file)
        names = [decode(n) for n in f["species/name"][()]]
        # the snapshot's own particles, without the fill rows (docs/output.md)
        pos = np.asarray(snapshot_particles(f, k, "position"), dtype=float)
        vel = np.asarray(snapshot_particles(f, k, "velocity"), dtype=float)
        rad = np.asarray(snapshot_particles(f, k, "radius"), dtype=float)
        spc = np.asarray(snapshot_particles(f, k, "species"), dtype=int)
        ids = np.asarray(snapshot_particles(f, k, "id"), dtype=int)
        if args.color_by == "layer":
            pos0 = np.asarray(snapshot_particles(f, 0, "position"), dtype=float)
            ids0 = np.asarray(snapshot_particles(f, 0, "id"), dtype=int)
        t = float(times[k])

    n = len(rad)
    if domain is None or len(domain) < 2:
        domain = np.array([np.nanmax(pos[:, 0] + rad), np.nanmax(pos[:, 1] + rad), 0.0]) if n else np.ones(3)
    width, height = float(domain[0]), float(domain[1])
    ok = np.isfinite(rad) & np.all(np.isfinite(pos), axis=1)

    # colours per particle
    legend = None
    cbar = None
    if args.color_by == "layer":
        # band of each particle's initial height, matched by id; the bands
        # span the heights of snapshot 0, and a particle that was not in
        # it (one fed in later) has none and is drawn grey
        if ids.min(initial=0) < 0 or ids0.min(initial=0) < 0:
            raise ToolError(f"{args.file}: snapshot holds invalid particle ids")
        y0_by_id = np.full(max(ids.max(initial=0), ids0.max(initial=0)) + 1, np.nan)
        y0_by_id[ids0] = pos0[:, 1]
        y0 = y0_by_id[ids]
        fin = np.isfinite(y0)
        first = pos0[:, 1][np.isfinite(pos0[:, 1])]
        lo, hi = (np.min(first), np.max(first)) if len(first) else (0.0, 1.0)
        span = hi - lo if hi > lo else 1.0
        band = np.clip(np.floor(np.nan_to_num((y0 - lo) / span * args.layers)).astype(int), 0, args.layers - 1)
        colours = layer_colours(np.where(fin, band, -1))
        label = f"coloured by initial height ({args.layers} layers)"
    elif args.color_by == "species":
        cmap = plt.get_cmap("tab10")
        colours = np.array([cmap(s % 10) for s in range(max(len(names), 1))])[np.clip(spc, 0, max(len(names) - 1, 0))]
        present = sorted(set(int(s) for s in spc[ok]))
        legend = [Line2D([], [], marker="o", linestyle="", markersize=9, markerfacecolor=cmap(s % 10),
                         markeredgecolor="k", markeredgewidth=0.5,
                         label=names[s] if 0 <= s < len(names) else f"species {s}") for s in present]
        label = "coloured by species"
    else:
        speed = np.linalg.norm(vel, axis=1)
        smax = float(np.nanmax(speed[ok])) if ok.any() else 0.0
        norm = matplotlib.colors.Normalize(vmin=0.0, vmax=smax if smax > 0 else 1.0)
        cmap = plt.get_cmap("viridis")
        colours = cmap(norm(np.nan_to_num(speed)))
        cbar = matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap)
        label = "coloured by speed"

    # figure sized to the box's aspect ratio
    aspect = height / width if width > 0 else 1.0
    fig_h = 8.0
    fig_w = min(max(fig_h / aspect, 3.0), 16.0) + (1.2 if cbar is not None else 0.4) + (1.5 if legend else 0.0)
    if fig_w > 16.0 and aspect < 0.5:  # wide boxes: size from the width instead
        fig_w = 16.0
        fig_h = max(3.0, fig_w * aspect + 1.0)
    fig, ax = plt.subplots(figsize=(fig_w, fig_h))
    shown = np.nonzero(ok)[0]
    draw_particles(ax, pos[shown], rad[shown], colours[shown], dim, width, height,
                   fig_h * args.dpi / max(height, 1e-30), edge_width=0.25, box_width=2.0)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    view = "2-D" if dim == 2 else "3-D, front view (x-y, seen from +z)"
    ax.set_title(f"{scene}   t = {t:.4g} s\n{view}, {n} particles, {label}", fontsize=10)
    if legend:
        ax.legend(handles=legend, title="species", loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    if cbar is not None:
        cb = fig.colorbar(cbar, ax=ax, label="|v| (m/s)", fraction=0.06, shrink=0.6, pad=0.04)
        fmt = matplotlib.ticker.ScalarFormatter(useMathText=True)
        fmt.set_powerlimits((-2, 3))
        cb.formatter = fmt
        cb.update_ticks()
    out = args.output
    if out is None:
        stem = os.path.splitext(os.path.basename(args.file))[0]
        out = f"{stem}_t{t:.4g}_{args.color_by}.png"
    save_figure(fig, out, args.dpi)
    print(f"{out}: snapshot {k} of {count} (t = {t:.6g} s), {n} particles, {label}")
    return 0


if __name__ == "__main__":
    run_tool(main, PROG)
