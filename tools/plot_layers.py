#!/usr/bin/python3
"""Coloured-layer panels of several runs at several times (thesis Fig 4.1, 4.11).

    tools/plot_layers.py RUN.h5 [RUN.h5 ...] --time T [--time T ...]
                         [--label TEXT ...] [--layers N] [-o fig.png] [--dpi DPI]

One row per run, one column per time (the snapshot nearest to T, seconds, or
`last`). The particles are split into N layers of equal count by their
height in snapshot 0 (ties by id) and keep their layer's colour, alternating
dark blue and yellow, as in the thesis' figures: the layers of
tools/layer_mixing.py, whose mixing index M (0 intact, about 1 mixed) each
panel's title gives and the tool prints as a table. 2-D runs are drawn in
the x-y plane; 3-D runs as a front view (seen from +z, nearer particles
drawn last). --label names the rows (default: the scene name of each file).
In a run whose particle count varies, a panel draws the particles of its
snapshot, those that entered after t = 0 in grey (they have no layer), and
M is that of layer_mixing.py: over the particles present both at t = 0 and
in the panel's snapshot.

Exit codes: 0 success, 2 bad input (missing file, not dpm output, time
outside a run, a snapshot sharing fewer particles with snapshot 0 than
there are layers, bad option), 1 anything unexpected.
"""
import argparse
import os

os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")

import numpy as np  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from dpm_output import (ToolError, decode, open_dpm, pick_snapshot, run_tool, save_figure,  # noqa: E402
                        snapshot_particles)
from draw_particles import draw_particles, layer_colours  # noqa: E402
from layer_mixing import initial_layers, mixing_index, snapshot_layers  # noqa: E402

PROG = "plot_layers.py"
REQUIRED = ("snapshots/count", "snapshots/time", "particles/position", "particles/radius", "particles/id")


def load_run(path, want_times, n_layers):
    """The panels of one run: per requested time the snapshot's time, the
    particles' positions and radii, their t = 0 layer and the mixing index."""
    with open_dpm(path, REQUIRED) as f:
        count = min(int(np.asarray(f["snapshots/count"]).reshape(-1)[0]), f["snapshots/time"].shape[0])
        if count <= 0:
            raise ToolError(f"{path}: holds no snapshot yet (snapshots/count = 0)")
        times = np.asarray(f["snapshots/time"][:count], dtype=float)
        picks = [pick_snapshot(times, t, path) for t in want_times]
        dim = int(f.attrs["dimension"]) if "dimension" in f.attrs else f["particles/position"].shape[2]
        domain = np.asarray(f.attrs["domain"], dtype=float) if "domain" in f.attrs else None
        scene = decode(f.attrs["scene_name"]) if "scene_name" in f.attrs else os.path.basename(path)
        initial, _ = initial_layers(f, path, n_layers)
        panels = []
        for k in picks:
            ids = np.asarray(snapshot_particles(f, k, "id"), dtype=np.int64)
            pos = np.asarray(snapshot_particles(f, k, "position"), dtype=float)
            rad = np.asarray(snapshot_particles(f, k, "radius"), dtype=float)
            if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(rad))):
                raise ToolError(f"{path}: snapshot {k} holds non-finite positions or radii")
            before, p, _ = snapshot_layers(initial, ids, pos[:, 1], n_layers, path, k)
            panels.append({"snapshot": int(k), "time": float(times[k]), "pos": pos, "rad": rad,
                           "layer": before, "mixing": mixing_index(p, n_layers)})
    if domain is None or len(domain) < 2:
        p = np.concatenate([q["pos"] for q in panels])
        r = np.concatenate([q["rad"] for q in panels])
        domain = np.array([np.max(p[:, 0] + r), np.max(p[:, 1] + r), 0.0])
    return {"path": path, "scene": scene, "dim": dim, "width": float(domain[0]), "height": float(domain[1]),
            "panels": panels}


def draw_panel(ax, run, panel, dpi, panel_height_in):
    px_per_m = panel_height_in * dpi / max(run["height"], 1e-30)
    draw_particles(ax, panel["pos"], panel["rad"], layer_colours(panel["layer"]), run["dim"], run["width"],
                   run["height"], px_per_m, edge_width=0.2, box_width=1.5)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_frame_on(False)


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="+", help="dpm output files, one row each")
    ap.add_argument("--time", action="append", required=True,
                    help="time in s of a column's snapshot (nearest is taken) or 'last'; repeat for more columns")
    ap.add_argument("--label", action="append", default=None, help="row label, one per file (default: scene name)")
    ap.add_argument("--layers", type=int, default=6, help="number of layers (default 6, as layer_mixing.py)")
    ap.add_argument("-o", "--output", default="layers.png", help="PNG to write (default layers.png)")
    ap.add_argument("--dpi", type=int, default=150, help="resolution of the PNG (default 150)")
    args = ap.parse_args(argv)
    if args.layers < 2:
        ap.error("--layers must be at least 2")
    if args.dpi < 10:
        ap.error("--dpi must be at least 10")
    if args.label is not None and len(args.label) != len(args.files):
        ap.error(f"--label given {len(args.label)} times for {len(args.files)} files")

    runs = [load_run(p, args.time, args.layers) for p in args.files]
    labels = args.label or [r["scene"] for r in runs]
    aspect = max(r["height"] / r["width"] if r["width"] > 0 else 1.0 for r in runs)
    panel_w = 2.2
    panel_h = min(panel_w * aspect, 6.0)
    ncol, nrow = len(args.time), len(runs)
    fig, axes = plt.subplots(nrow, ncol, figsize=(panel_w * ncol + 0.6, (panel_h + 0.5) * nrow + 0.4),
                             squeeze=False)
    print(f"{'run':<24} " + " ".join(f"{'t (s)':>8} {'M':>6}" for _ in args.time))
    for i, (run, label) in enumerate(zip(runs, labels)):
        cells = []
        for j, panel in enumerate(run["panels"]):
            ax = axes[i][j]
            draw_panel(ax, run, panel, args.dpi, panel_h)
            ax.set_title(f"t = {panel['time']:.3g} s, M = {panel['mixing']:.2f}", fontsize=8)
            if j == 0:
                ax.set_ylabel(label, fontsize=9)
            cells.append(f"{panel['time']:8.4g} {panel['mixing']:6.3f}")
        print(f"{label:<24} " + " ".join(cells))
    fig.suptitle(f"{args.layers} layers by initial height (equal counts); M: 0 intact, about 1 mixed", fontsize=9)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 1.0 - 0.4 / fig.get_figheight()))  # room for the suptitle
    save_figure(fig, args.output, args.dpi, tight=False)
    print(f"{args.output}: {nrow} run(s) x {ncol} time(s)")
    return 0


if __name__ == "__main__":
    run_tool(main, PROG)
