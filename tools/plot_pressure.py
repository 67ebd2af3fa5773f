#!/usr/bin/python3
"""Draw a pressure probe's time series (thesis Fig 4.2 style) and print the RMS of its fluctuation.

    tools/plot_pressure.py OUT.h5 [--probe NAME] [--skip SECONDS] [--absolute]
                           [-o fig.png] [--dpi DPI]

Reads the series column p_NAME of a run whose scene has a [[probes]] entry
of kind "pressure" (--probe may be left out when the run has exactly one).
The RMS of the pressure fluctuation is taken over the rows with
t >= --skip (default 0; the thesis ignores the first ~2 s of start-up):
RMS = sqrt(mean((p - mean p)^2)), with the mean over the same rows. It is
printed and put in the title. The curve is p minus that mean (Pa) against
time (s), or the absolute pressure with --absolute; the skipped start is
shaded.

Exit codes: 0 success, 2 bad input (missing file, not dpm output, no such
probe column, no rows after --skip, bad option), 1 anything unexpected.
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

from dpm_output import (ToolError, decode, open_dpm, pressure_fluctuation, read_pressure_probe,  # noqa: E402
                        run_tool, save_figure)

PROG = "plot_pressure.py"
REQUIRED = ("series/count", "series/time")


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("file", help="dpm output file OUT/<scene-name>.h5")
    ap.add_argument("--probe", default=None, help="probe name (series column p_NAME); may be left out when the "
                    "run has one pressure probe")
    ap.add_argument("--skip", type=float, default=0.0, help="ignore the rows before this time in the mean and "
                    "the RMS (s, default 0)")
    ap.add_argument("--absolute", action="store_true", help="plot the absolute pressure instead of p - mean")
    ap.add_argument("-o", "--output", default=None, help="PNG to write (default: <file stem>_p_<probe>.png)")
    ap.add_argument("--dpi", type=int, default=150, help="resolution of the PNG (default 150)")
    args = ap.parse_args(argv)
    if args.dpi < 10:
        ap.error("--dpi must be at least 10")
    if not np.isfinite(args.skip) or args.skip < 0:
        ap.error("--skip must be a time of 0 s or more")

    with open_dpm(args.file, REQUIRED) as f:
        args.probe, t, p = read_pressure_probe(f, args.file, args.probe)
        scene = decode(f.attrs["scene_name"]) if "scene_name" in f.attrs else os.path.basename(args.file)
    try:
        mean, rms, keep = pressure_fluctuation(t, p, args.skip)
    except ValueError:
        raise ToolError(f"--skip {args.skip:g} s leaves no row: the run's series ends at t = {t[-1]:g} s")

    fig, ax = plt.subplots(figsize=(9, 4))
    y = p if args.absolute else p - mean
    ax.plot(t, y, color="tab:blue", linewidth=0.8)
    if args.skip > t[0]:
        ax.axvspan(t[0], min(args.skip, t[-1]), color="0.9", zorder=0, label=f"skipped (t < {args.skip:g} s)")
        ax.legend(loc="upper right", fontsize=8)
    if not args.absolute:
        ax.axhline(0.0, color="0.5", linewidth=0.5)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("pressure (Pa)" if args.absolute else "p - mean (Pa)")
    ax.set_xlim(t[0], t[-1] if t[-1] > t[0] else t[0] + 1e-12)
    ax.set_title(f"{scene}: probe {args.probe}, RMS of the fluctuation {rms:.4g} Pa (t >= {args.skip:g} s), "
                 f"mean {mean:.6g} Pa", fontsize=10)
    out = args.output or f"{os.path.splitext(args.file)[0]}_p_{args.probe}.png"
    save_figure(fig, out, args.dpi)
    print(f"{PROG}: probe {args.probe}: {int(np.sum(keep))} rows with t >= {args.skip:g} s, mean {mean:.10g} Pa, "
          f"RMS of the fluctuation {rms:.10g} Pa")
    print(f"{PROG}: wrote {out}")
    return 0


if __name__ == "__main__":
    run_tool(main, PROG)
