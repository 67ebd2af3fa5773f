#!/usr/bin/python3
"""Draw a gas field of a dpm output file: void fraction or pressure with velocity arrows.

    tools/plot_fields.py OUT.h5 [--time T|last] [--field void_fraction|pressure|speed]
                         [--arrows N] [-o fig.png] [--dpi DPI]

The snapshot nearest to T (seconds; `last`, the default, takes the last one
written) of a run with an enabled [gas] is drawn as a map of the cell values
over the box, with the gas velocity (the cell-centred mean of the face
velocities, /gas/cell_velocity) as arrows on about N columns (default 20).
`pressure` is drawn relative to its value in the top row of cells (so that the
hydrostatic and frictional pressure differences show, not the 1e5 Pa
offset); `speed` is the magnitude of the gas velocity.

Exit codes: 0 success, 2 bad input (missing file, not dpm output, no gas
fields, time outside the run, bad option), 1 anything unexpected.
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

from dpm_output import ToolError, decode, open_dpm, pick_snapshot, run_tool, save_figure  # noqa: E402

PROG = "plot_fields.py"
REQUIRED = ("snapshots/count", "snapshots/time", "gas/x_faces", "gas/y_faces", "gas/void_fraction",
            "gas/pressure", "gas/cell_velocity")


def require_gas(f, path):
    if "gas" not in f:
        f.close()
        raise ToolError(f"{path}: holds no gas fields: the run had no enabled [gas] table")


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("file", help="dpm output file OUT/<scene-name>.h5")
    ap.add_argument("--time", default="last", help="time in s of the snapshot to draw (nearest is taken), or 'last'")
    ap.add_argument("--field", default="void_fraction", choices=("void_fraction", "pressure", "speed"),
                    help="the map to draw (default: void_fraction)")
    ap.add_argument("--arrows", type=int, default=20, help="about this many arrow columns (0: none; default 20)")
    ap.add_argument("-o", "--output", default=None, help="PNG to write (default: <file stem>_<field>_t<time>.png)")
    ap.add_argument("--dpi", type=int, default=150, help="resolution of the PNG (default 150)")
    args = ap.parse_args(argv)
    if args.arrows < 0:
        ap.error("--arrows must be 0 or more")
    if args.dpi < 10:
        ap.error("--dpi must be at least 10")

    with open_dpm(args.file, REQUIRED, require_gas) as f:
        count = int(np.asarray(f["snapshots/count"]).reshape(-1)[0])
        if count <= 0:
            raise ToolError(f"{args.file}: holds no snapshot yet (snapshots/count = 0)")
        count = min(count, f["snapshots/time"].shape[0])
        times = np.asarray(f["snapshots/time"][:count], dtype=float)
        k = pick_snapshot(times, args.time, args.file)
        scene = decode(f.attrs["scene_name"]) if "scene_name" in f.attrs else os.path.basename(args.file)
        xf = np.asarray(f["gas/x_faces"][()], dtype=float)
        yf = np.asarray(f["gas/y_faces"][()], dtype=float)
        eps = np.asarray(f["gas/void_fraction"][k], dtype=float)  # [ny, nx]
        p = np.asarray(f["gas/pressure"][k], dtype=float)
        vel = np.asarray(f["gas/cell_velocity"][k], dtype=float)  # [ny, nx, 2]
        t = float(times[k])

    if args.field == "void_fraction":
        values, label, cmap = eps, "void fraction", "viridis"
    elif args.field == "pressure":
        values, label, cmap = p - np.mean(p[-1, :]), "p - p(top row) (Pa)", "coolwarm"
    else:
        values, label, cmap = np.hypot(vel[..., 0], vel[..., 1]), "gas speed (m/s)", "magma"

    width, height = xf[-1] - xf[0], yf[-1] - yf[0]
    aspect = height / width if width > 0 else 1.0
    fig_h = 8.0
    fig_w = min(max(fig_h / aspect, 3.0), 16.0) + 1.5
    fig, ax = plt.subplots(figsize=(fig_w, fig_h))
    mesh = ax.pcolormesh(xf, yf, values, cmap=cmap, shading="flat")
    fig.colorbar(mesh, ax=ax, label=label)
    if args.arrows > 0:
        nx = values.shape[1]
        stride = max(1, int(round(nx / args.arrows)))
        xc = 0.5 * (xf[:-1] + xf[1:])
        yc = 0.5 * (yf[:-1] + yf[1:])
        X, Y = np.meshgrid(xc[::stride], yc[::stride])
        U = vel[::stride, ::stride, 0]
        V = vel[::stride, ::stride, 1]
        ax.quiver(X, Y, U, V, color="w", edgecolor="k", linewidth=0.3, angles="xy")
    ax.set_xlim(xf[0], xf[-1])
    ax.set_ylim(yf[0], yf[-1])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{scene}: {args.field.replace('_', ' ')}, t = {t:.4g} s")
    out = args.output or f"{os.path.splitext(args.file)[0]}_{args.field}_t{t:.4g}.png"
    save_figure(fig, out, args.dpi)
    print(f"{PROG}: wrote {out} ({args.field} at t = {t:g} s, snapshot {k} of {count})")
    return 0


if __name__ == "__main__":
    run_tool(main, PROG)
