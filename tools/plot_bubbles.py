#!/usr/bin/python3
"""Draw bubble-injection snapshots like thesis Fig 5.6: the void fraction with the particles, one row per run.

    tools/plot_bubbles.py [--hs HS.h5] [--ss SS.h5] [FILE.h5 ...]
                          [--times 0.05,0.10,0.15,0.20] [--no-particles]
                          [--vmin 0.35] [-o fig.png] [--dpi DPI]

One or two runs of the same scene (e.g. cases/bubble_injection.toml with
the hard-sphere and the soft-sphere model) are drawn side by side in time:
one row per run (--hs first, then --ss, then the positional files, at most
four rows), one column per time of --times (default 0.05, 0.10, 0.15 and
0.20 s, thesis Fig 5.6). Each panel shows the snapshot nearest to its time
(the time actually drawn is in the panel title): the gas void fraction of
the cells as a colour map (one colour bar for all panels, from --vmin to 1)
and, unless --no-particles, the particles as black discs of their true
size (at the default --dpi a particle of 1 mm is about 2 pixels). A row is
labelled with the run's particle model (read from the scene stored in the
file) and its file name. A time after a run's last snapshot (a run that
stopped early, exit code 3) leaves that panel empty with a note, and the
tool says so; a time before the first snapshot is an error.

If a run has bubble probes (series columns d_<name>), their values at the
series rows nearest to the panel times are printed.

Exit codes: 0 success, 2 bad input (missing file, not dpm output, a run
without gas fields, bad option, no panel to draw), 1 anything unexpected.
"""
import argparse
import os
import re

# Let a running (or killed) simulation's file be read: dpm keeps it open for
# writing, and HDF5's file locking would otherwise refuse a second opener.
os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")

import numpy as np  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from dpm_output import (ToolError, decode, open_dpm, pick_snapshot, run_tool, save_figure,  # noqa: E402
                        snapshot_particles)

PROG = "plot_bubbles.py"
REQUIRED = ("snapshots/count", "snapshots/time", "particles/position", "particles/radius", "gas/x_faces",
            "gas/y_faces", "gas/void_fraction")
DEFAULT_TIMES = "0.05,0.10,0.15,0.20"


def require_gas(f, path):
    if "gas" not in f:
        f.close()
        raise ToolError(f"{path}: holds no gas fields: the run had no enabled [gas] table")


def model_of(f):
    """The particle model of the run, from the scene text stored in the file."""
    text = decode(f.attrs["scene_text"]) if "scene_text" in f.attrs else ""
    m = re.search(r'^\s*model\s*=\s*[\'"]([a-z-]+)[\'"]', text, re.M)
    return m.group(1) if m else "soft-sphere"  # the parser's default


def parse_times(text):
    try:
        times = [float(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise ToolError(f"--times must be a comma-separated list of times in s, got '{text}'")
    if not times or not all(np.isfinite(times)):
        raise ToolError(f"--times must be a comma-separated list of finite times in s, got '{text}'")
    return times


def read_run(path, label, want_times, particles):
    """Reads the panels of one run: per wanted time (eps, x, y, t) or None
    when the run ended before it."""
    with open_dpm(path, REQUIRED, require_gas) as f:
        count = int(np.asarray(f["snapshots/count"]).reshape(-1)[0])
        if count <= 0:
            raise ToolError(f"{path}: holds no snapshot yet (snapshots/count = 0)")
        count = min(count, f["snapshots/time"].shape[0])
        times = np.asarray(f["snapshots/time"][:count], dtype=float)
        model = model_of(f)
        run = {"path": path, "label": label or model.replace("-", " "), "model": model,
               "scene": decode(f.attrs["scene_name"]) if "scene_name" in f.attrs else os.path.basename(path),
               "xf": np.asarray(f["gas/x_faces"][()], dtype=float),
               "yf": np.asarray(f["gas/y_faces"][()], dtype=float), "end": float(times[-1]), "panels": []}
        tol = 1e-9 * max(1.0, abs(times[-1])) + 1e-12
        for t in want_times:
            if t > times[-1] + tol and t - times[-1] > 0.5 * (times[-1] - times[-2] if count > 1 else 0.0):
                run["panels"].append(None)  # the run stopped before it
                continue
            k = pick_snapshot(times, min(t, times[-1]), path)
            # the snapshot's own particles, without the fill rows (docs/output.md)
            pos = np.asarray(snapshot_particles(f, k, "position"), dtype=float) if particles else None
            rad = np.asarray(snapshot_particles(f, k, "radius"), dtype=float) if particles else None
            run["panels"].append({"eps": np.asarray(f["gas/void_fraction"][k], dtype=float),
                                  "pos": pos, "radius": rad, "t": float(times[k]), "k": k})
        # bubble probes: the series values nearest to the wanted times
        run["bubbles"] = {}
        if "series" in f and "series/count" in f:
            nt = int(np.asarray(f["series/count"]).reshape(-1)[0])
            st = np.asarray(f["series/time"][:nt], dtype=float) if nt > 0 else np.zeros(0)
            for name in sorted(f["series"].keys()):
                if name.startswith("d_") and nt > 0:
                    d = np.asarray(f["series/" + name][:nt], dtype=float)
                    run["bubbles"][name] = [(float(st[i]), float(d[i]))
                                            for i in (int(np.argmin(np.abs(st - t))) for t in want_times)
                                            if t <= st[-1] + tol]
    return run


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="*", help="dpm output files OUT/<scene-name>.h5 (one row each)")
    ap.add_argument("--hs", help="output of the hard-sphere run (first row)")
    ap.add_argument("--ss", help="output of the soft-sphere run (row after --hs)")
    ap.add_argument("--times", default=DEFAULT_TIMES,
                    help=f"comma-separated times in s, one column each (default {DEFAULT_TIMES})")
    ap.add_argument("--no-particles", action="store_true", help="draw the void fraction only")
    ap.add_argument("--vmin", type=float, default=0.35, help="void fraction at the bottom of the colour scale "
                    "(default 0.35; the top is 1)")
    ap.add_argument("-o", "--output", default=None, help="PNG to write (default: <first file stem>_bubbles.png)")
    ap.add_argument("--dpi", type=int, default=150, help="resolution of the PNG (default 150)")
    args = ap.parse_args(argv)
    if args.dpi < 10:
        ap.error("--dpi must be at least 10")
    if not (0.0 <= args.vmin < 1.0):
        ap.error("--vmin must lie in [0, 1)")
    rows = ([(args.hs, "hard sphere")] if args.hs else []) + ([(args.ss, "soft sphere")] if args.ss else []) + \
        [(p, None) for p in args.files]
    if not rows:
        ap.error("give one or more output files (--hs, --ss or positional)")
    if len(rows) > 4:
        ap.error(f"at most 4 runs (rows), got {len(rows)}")
    want = parse_times(args.times)
    runs = [read_run(p, label, want, not args.no_particles) for p, label in rows]
    if all(pnl is None for r in runs for pnl in r["panels"]):
        raise ToolError("no panel to draw: every time of --times is after the end of every run")

    xf, yf = runs[0]["xf"], runs[0]["yf"]
    width, height = xf[-1] - xf[0], yf[-1] - yf[0]
    panel_w = 2.6
    panel_h = panel_w * height / width if width > 0 else panel_w
    ncol, nrow = len(want), len(runs)
    fig, axes = plt.subplots(nrow, ncol, figsize=(panel_w * ncol + 1.6, panel_h * nrow + 0.9), squeeze=False,
                             constrained_layout=True, dpi=args.dpi)
    mesh = None
    dots = []  # (axes, panel) with particles, drawn once the layout is fixed
    for r, run in enumerate(runs):
        for c, t in enumerate(want):
            ax = axes[r][c]
            ax.set_xlim(run["xf"][0], run["xf"][-1])
            ax.set_ylim(run["yf"][0], run["yf"][-1])
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            pnl = run["panels"][c]
            if pnl is None:
                ax.text(0.5, 0.5, f"no snapshot\n(the run ends\nat t = {run['end']:.4g} s)", ha="center",
                        va="center", transform=ax.transAxes)
                ax.set_title(f"t = {t:g} s", fontsize=10)
                print(f"{PROG}: {run['path']}: no snapshot at t = {t:g} s (the run ends at t = {run['end']:g} s)")
            else:
                mesh = ax.pcolormesh(run["xf"], run["yf"], pnl["eps"], cmap="viridis", vmin=args.vmin, vmax=1.0,
                                     shading="flat")
                if pnl["pos"] is not None and len(pnl["pos"]):
                    dots.append((ax, pnl))
                ax.set_title(f"t = {pnl['t']:.3g} s", fontsize=10)
            if c == 0:
                ax.set_ylabel(f"{run['label']}\n{os.path.basename(run['path'])}", fontsize=9)
    if mesh is not None:
        fig.colorbar(mesh, ax=axes, shrink=0.8, label="void fraction")
    fig.suptitle(f"{runs[0]['scene']}: void fraction" + ("" if args.no_particles else " and particles"))
    if dots:
        fig.canvas.draw()  # lays the panels out: their size on the page is known from here
    for ax, pnl in dots:
        # discs of their true diameter: points per metre of this panel
        x0, x1 = ax.get_xlim()
        pt_per_m = ax.get_window_extent().width * 72.0 / fig.dpi / (x1 - x0)
        ax.scatter(pnl["pos"][:, 0], pnl["pos"][:, 1], s=(2.0 * pnl["radius"] * pt_per_m) ** 2, c="k",
                   marker="o", linewidths=0, alpha=0.75, rasterized=True)
    out = args.output or f"{os.path.splitext(runs[0]['path'])[0]}_bubbles.png"
    save_figure(fig, out, args.dpi, tight=False)
    for run in runs:
        drawn = ", ".join(f"{p['t']:g}" for p in run["panels"] if p is not None)
        print(f"{PROG}: {run['path']} ({run['model']}): snapshots at t = {drawn} s")
        for name, vals in run["bubbles"].items():
            print(f"{PROG}:   {name}: " + ", ".join(f"{d:.4g} m at t = {ts:g} s" for ts, d in vals))
    print(f"{PROG}: wrote {out} ({nrow} x {ncol} panels)")
    return 0


if __name__ == "__main__":
    run_tool(main, PROG)
