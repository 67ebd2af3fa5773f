#!/usr/bin/python3
"""Draw and report a riser run (thesis ch. 7, Figs 7.1-7.6; cases/riser.toml).

    tools/plot_riser.py OUT.h5 [--from T0] [--stats NAME] [--heights 0.2,1.0]
                        [--time T] [--zoom Y0,Y1] [--window S] [-o fig.png] [--dpi DPI]

Panels: the hold-up N(t) (series `particles`); the outlet solids mass flux
against time (series `outlet_mass_flux`, a running mean over --window
seconds) with the feed's flux; the whole riser and a zoomed section
(default 1.0 to 1.2 m, Fig 7.2) at the snapshot nearest --time (default the
last); the time-averaged radial profiles of the solids fraction and of the
vertical solids flux at --heights (the gas-grid row that holds each height,
Figs 7.3-7.4) and the axial profile of the solids fraction (Fig 7.6), from
the in-run statistics entry --stats (an eulerian entry on the gas grid;
default: the first such entry).

The vertical solids flux of a 2-D run is the statistics' mass_flux (kg per
metre of width and second) divided by the mean particle diameter: the
thesis' cross-section is width x D_p (ch. 7 §2), so it is in the units of
G_s; 3-D: mass_flux as it is.

Prints, over the series rows with t >= --from (default: the statistics'
first sample, else the last half of the run): the mean hold-up, the mean
outlet and the feed's mass flux (each the mean of the rows' interval
fluxes), and each profile's values per cell.

Exit codes: 0 success, 2 bad input (missing file, not dpm output, not an
open scene, no such statistics entry or height).
"""
import argparse
import os

from dpm_output import ToolError, decode, open_dpm, particle_count, pick_snapshot, run_tool, save_figure, \
    series_rows, snapshot_particles, statistics_entries

import numpy as np  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from draw_particles import draw_particles  # noqa: E402

PROG = "plot_riser.py"


def numbers(text, what, count=None):
    try:
        v = [float(x) for x in text.split(",")]
    except ValueError:
        raise ToolError(f"{what} must be comma-separated numbers, got '{text}'")
    if count is not None and len(v) != count:
        raise ToolError(f"{what} must be {count} numbers, got '{text}'")
    return v


def running_mean(t, v, window):
    """The mean of v over the rows within `window` seconds before each row."""
    out = np.empty_like(v)
    start = 0
    csum = np.concatenate(([0.0], np.cumsum(v)))
    for i in range(len(t)):
        while t[start] < t[i] - window + 1e-12:
            start += 1
        out[i] = (csum[i + 1] - csum[start]) / (i + 1 - start)
    return out


def read_run(path, stats_name):
    with open_dpm(path, ("series/count", "series/time", "snapshots/count")) as f:
        if "series/particles" not in f or "series/outlet_mass_flux" not in f:
            raise ToolError(f"{path}: has no open-boundary series columns (particles, outlet_mass_flux): "
                            "not a run with [[particles.feeds]] or [[particles.outlets]]")
        rows = series_rows(f, path)
        run = {"scene": decode(f.attrs["scene_name"]) if "scene_name" in f.attrs else os.path.basename(path)}
        for c in ("time", "particles", "outlet_mass_flux", "feed_mass_flux", "fed", "removed"):
            run[c] = np.asarray(f["series/" + c][:rows], dtype=float)
        run["dim"] = int(f.attrs["dimension"])
        run["width"], run["height"] = float(f.attrs["domain"][0]), float(f.attrs["domain"][1])
        run["snap_times"] = np.asarray(f["snapshots/time"][:int(f["snapshots/count"][0])], dtype=float)
        run["file"] = path
        stats = None
        if "statistics" in f:
            names = statistics_entries(f, "eulerian")
            if stats_name is not None:
                if stats_name not in names:
                    raise ToolError(f"{path}: no eulerian statistics entry '{stats_name}' (has: "
                                    f"{', '.join(names) if names else 'none'})")
                names = [stats_name]
            if names:
                g = f["statistics/" + names[0]]
                samples = int(np.asarray(g["samples"]).reshape(-1)[0])
                if samples > 0:
                    stats = {"name": names[0], "samples": samples,
                             "sample_times": np.asarray(g["sample_times"], dtype=float),
                             "region": np.asarray(g.attrs["region"], dtype=float),
                             "solids": np.asarray(g["solids_fraction"], dtype=float),
                             "flux": np.asarray(g["mass_flux"], dtype=float)[..., 1]}
        elif stats_name is not None:
            raise ToolError(f"{path}: holds no statistics (the scene has no [[statistics]])")
        # the mean diameter of the particles of the last snapshot (the flux's depth in 2-D)
        ns = len(run["snap_times"])
        diam = []
        for k in range(ns - 1, -1, -1):
            if particle_count(f, k) > 0:
                diam = 2.0 * snapshot_particles(f, k, "radius")
                break
        run["diameter"] = float(np.mean(diam)) if len(diam) else float("nan")
    run["stats"] = stats
    return run


def snapshot(path, k):
    with open_dpm(path, ("snapshots/count", "particles/position", "particles/radius")) as f:
        return snapshot_particles(f, k, "position"), snapshot_particles(f, k, "radius")


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("file", help="dpm output file OUT/<scene-name>.h5 of a riser run")
    ap.add_argument("--from", dest="t0", type=float, default=None,
                    help="the averages' start, s (default: the statistics' first sample, else half the run)")
    ap.add_argument("--stats", default=None, help="the eulerian [[statistics]] entry (default: the first)")
    ap.add_argument("--heights", default="0.2,1.0", help="heights of the radial profiles, m (default 0.2,1.0)")
    ap.add_argument("--time", default="last", help="the snapshot drawn: a time in s or 'last' (default)")
    ap.add_argument("--zoom", default="1.0,1.2", help="the zoomed section, y0,y1 in m (default 1.0,1.2)")
    ap.add_argument("--window", type=float, default=0.1, help="running mean of the outlet flux, s (default 0.1)")
    ap.add_argument("-o", "--output", default=None, help="PNG to write (default: <file stem>_riser.png)")
    ap.add_argument("--dpi", type=int, default=120, help="resolution of the PNG (default 120)")
    args = ap.parse_args(argv)
    if args.dpi < 10:
        ap.error("--dpi must be at least 10")
    if not args.window > 0:
        ap.error("--window must be positive")
    heights = numbers(args.heights, "--heights")
    zoom = numbers(args.zoom, "--zoom", 2)

    run = read_run(args.file, args.stats)
    t = run["time"]
    st = run["stats"]
    t0 = args.t0 if args.t0 is not None else (float(st["sample_times"][0]) if st else 0.5 * float(t[-1]))
    keep = t >= t0 - 1e-12
    if not np.any(keep):
        raise ToolError(f"{args.file}: no series row at t >= {t0:g} s (the run ends at {t[-1]:g} s)")
    hold = float(np.mean(run["particles"][keep]))
    # the fluxes from the first row at or after t0 to the last: the means of
    # the later rows' interval fluxes (each over its interval since the row
    # before; equal intervals)
    rows = np.flatnonzero(keep)[1:]  # the intervals within (t_first, t_end]
    gs = float(np.mean(run["feed_mass_flux"][rows])) if len(rows) else float("nan")
    flux = float(np.mean(run["outlet_mass_flux"][rows])) if len(rows) else float("nan")
    print(f"{run['scene']}: t = {t[0]:g} to {t[-1]:g} s; averages over t >= {t0:g} s")
    print(f"  hold-up: {hold:.6g} particles (mean of the series rows); now {int(run['particles'][-1])}")
    print(f"  outlet mass flux: {flux:.6g} kg/(m^2 s); fed: {gs:.6g} kg/(m^2 s)")

    fig = plt.figure(figsize=(15, 8))
    grid = fig.add_gridspec(2, 5, width_ratios=[1.6, 1.6, 0.5, 0.9, 1.6])
    ax = fig.add_subplot(grid[0, 0])
    ax.plot(t, run["particles"], "k-", linewidth=1.2)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("particles in the riser")
    ax.set_title("hold-up", fontsize=10)
    ax = fig.add_subplot(grid[1, 0])
    ax.plot(t, running_mean(t, run["outlet_mass_flux"], args.window), "tab:blue", linewidth=1.0,
            label=f"outlet ({args.window:g} s mean)")
    ax.axhline(gs, color="k", linestyle="--", linewidth=1.0, label=f"fed {gs:.3g}")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("solids mass flux (kg/m² s)")
    ax.legend(fontsize=8)
    ax.set_title("outlet flux (Fig 7.1)", fontsize=10)

    k = pick_snapshot(run["snap_times"], args.time, args.file)
    pos, rad = snapshot(args.file, k)
    colours = np.tile(matplotlib.colors.to_rgba("#1f4e9c"), (len(rad), 1))
    W, H = run["width"], run["height"]
    ax = fig.add_subplot(grid[:, 2])
    draw_particles(ax, pos, rad, colours, run["dim"], W, H, 200.0 / H, 0.0, 0.5)
    ax.set_title(f"t = {run['snap_times'][k]:g} s", fontsize=9)
    ax.set_xticks([0, W])
    ax = fig.add_subplot(grid[:, 3])
    sel = (pos[:, 1] > zoom[0] - 0.01) & (pos[:, 1] < zoom[1] + 0.01)
    draw_particles(ax, pos[sel], rad[sel], colours[sel], run["dim"], W, H, 600.0 / (zoom[1] - zoom[0]), 0.2, 0.8)
    ax.set_ylim(zoom[0], zoom[1])
    ax.set_xlim(0.0, W)
    ax.set_title(f"{zoom[0]:g}-{zoom[1]:g} m (Fig 7.2)", fontsize=9)

    if st:
        ny, nx = st["solids"].shape
        x0, x1, y0, y1 = st["region"]
        dx, dy = (x1 - x0) / nx, (y1 - y0) / ny
        xc = x0 + (np.arange(nx) + 0.5) * dx
        yc = y0 + (np.arange(ny) + 0.5) * dy
        depth = run["diameter"] if run["dim"] == 2 else 1.0
        ax = fig.add_subplot(grid[0, 1])
        axf = fig.add_subplot(grid[1, 1])
        for h in heights:
            j = int(np.floor((h - y0) / dy))
            if not 0 <= j < ny:
                raise ToolError(f"--heights: {h:g} m is outside the statistics' region y = {y0:g} to {y1:g} m")
            ax.plot(xc, st["solids"][j], "o-", markersize=3, label=f"y = {h:g} m")
            axf.plot(xc, st["flux"][j] / depth, "o-", markersize=3, label=f"y = {h:g} m")
            print(f"  radial profile at y = {h:g} m (row {j}, {yc[j] - 0.5 * dy:g}-{yc[j] + 0.5 * dy:g} m): "
                  f"solids fraction {' '.join(f'{v:.4g}' for v in st['solids'][j])}; vertical solids flux "
                  f"(kg/m^2 s) {' '.join(f'{v:.4g}' for v in st['flux'][j] / depth)}")
        ax.set_ylabel("solids fraction")
        ax.set_title(f"radial profiles ({st['samples']} samples, Fig 7.3)", fontsize=10)
        ax.legend(fontsize=8)
        axf.axhline(0.0, color="0.6", linewidth=0.5)
        axf.set_xlabel("x (m)")
        axf.set_ylabel("vertical solids flux (kg/m² s)")
        axf.set_title("(Fig 7.4)", fontsize=10)
        ax = fig.add_subplot(grid[:, 4])
        axial = np.mean(st["solids"], axis=1)
        ax.plot(axial, yc, "k-")
        ax.set_xlabel("solids fraction (width mean)")
        ax.set_ylabel("y (m)")
        ax.set_title("axial profile (Fig 7.6)", fontsize=10)
        print(f"  axial profile (width mean per row, bottom up): {' '.join(f'{v:.4g}' for v in axial)}")
    else:
        print("  no statistics averages (no eulerian [[statistics]] entry with samples): no profiles")
    fig.suptitle(f"{run['scene']}", fontsize=11)
    fig.tight_layout()
    out = args.output or os.path.splitext(args.file)[0] + "_riser.png"
    save_figure(fig, out, args.dpi, tight=False)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    run_tool(main, PROG)
