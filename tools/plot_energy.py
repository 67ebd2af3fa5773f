#!/usr/bin/python3
"""Draw the energy ledger of a dpm run (thesis Figs 4.6-4.7 style).

    tools/plot_energy.py OUT.h5 [-o fig.png] [--dpi DPI]

Top panel: kinetic, potential, rotational, elastic and dissipated energy and
their sum `total` against time, each divided by the initial total energy
E_tot(0) (potential energy is m g y, measured from the floor y = 0; the
dissipated energy is positive by definition and grows with time).
Bottom panel: the relative drift of the total, (E_tot(t) - E_tot(0)) / E_tot(0).

Prints the largest relative drift of `total` and when it occurred.
If E_tot(0) is zero, the energies are divided by the largest |energy| in the
run instead (and the figure says so).

Exit codes: 0 success, 2 bad input (missing file, not dpm output, no rows).
"""
import argparse
import os

from dpm_output import decode, open_dpm, run_tool, save_figure, series_rows

import numpy as np  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402

PROG = "plot_energy.py"
# (column, label, colour, line style); columns missing from the file are skipped
COMPONENTS = (
    ("kinetic", "kinetic", "tab:red", "-"),
    ("potential", "potential", "tab:blue", "-"),
    ("rotational", "rotational", "tab:purple", "-"),
    ("elastic", "elastic (contacts)", "tab:olive", "-"),
    ("dissipated", "dissipated", "tab:orange", "-"),
    ("drag", "drag input", "tab:green", "-"),
    ("total", "total", "k", "--"),
)


def read_series(path):
    with open_dpm(path, ("series/count", "series/time", "series/total")) as f:
        rows = series_rows(f, path)
        cols = {name: np.asarray(f["series/" + name][:rows], dtype=float)
                for name, *_ in COMPONENTS if "series/" + name in f}
        time = np.asarray(f["series/time"][:rows], dtype=float)
        scene = decode(f.attrs["scene_name"]) if "scene_name" in f.attrs else os.path.basename(path)
    return scene, time, cols


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("file", help="dpm output file OUT/<scene-name>.h5")
    ap.add_argument("-o", "--output", default=None, help="PNG to write (default: <file stem>_energy.png)")
    ap.add_argument("--dpi", type=int, default=150, help="resolution of the PNG (default 150)")
    args = ap.parse_args(argv)
    if args.dpi < 10:
        ap.error("--dpi must be at least 10")

    scene, time, cols = read_series(args.file)
    total = cols["total"]
    e0 = float(total[0])
    scale, scale_label = e0, "E / E_tot(0)"
    if not np.isfinite(e0) or abs(e0) < 1e-300:
        big = max((np.nanmax(np.abs(v)) for v in cols.values() if np.isfinite(v).any()), default=0.0)
        scale = big if big > 0 else 1.0
        scale_label = f"E / {scale:.3g} J (E_tot(0) = 0)"
    drift = (total - e0) / scale
    worst = int(np.nanargmax(np.abs(drift))) if np.isfinite(drift).any() else 0

    fig, (ax, axd) = plt.subplots(2, 1, figsize=(8, 7), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    for name, label, colour, style in COMPONENTS:
        if name in cols:
            ax.plot(time, cols[name] / scale, style, color=colour, label=label, linewidth=1.5)
    ax.axhline(0.0, color="0.6", linewidth=0.5)
    ax.set_ylabel(scale_label)
    ax.set_title(f"{scene}: energy ledger (E_tot(0) = {e0:.4g} J)", fontsize=11)
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), borderaxespad=0.0)
    ax.grid(True, alpha=0.3)
    axd.plot(time, drift, color="k", linewidth=1.0)
    axd.plot([time[worst]], [drift[worst]], "o", color="tab:red", markersize=4)
    axd.axhline(0.0, color="0.6", linewidth=0.5)
    axd.set_ylabel("(E_tot - E_tot(0)) / E_tot(0)" if scale == e0 else "total drift", fontsize=9)
    axd.set_xlabel("t (s)")
    axd.grid(True, alpha=0.3)
    fmt = matplotlib.ticker.ScalarFormatter(useMathText=True)
    fmt.set_powerlimits((-2, 3))
    axd.yaxis.set_major_formatter(fmt)
    out = args.output or os.path.splitext(os.path.basename(args.file))[0] + "_energy.png"
    save_figure(fig, out, args.dpi)
    print(f"{out}: {len(time)} rows, t = {time[0]:.6g} s to {time[-1]:.6g} s, E_tot(0) = {e0:.6g} J")
    print(f"largest relative drift of total: {drift[worst]:.3e} at t = {time[worst]:.6g} s")
    return 0


if __name__ == "__main__":
    run_tool(main, PROG)
