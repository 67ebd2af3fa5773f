#!/usr/bin/python3
"""Analyse a pressure probe's signal (thesis ch. 4): RMS, dominant frequency, collisional dissipation rate.

    tools/pressure_signal.py OUT.h5 [--probe NAME] [--skip T0] [--segment SECONDS]
                             [-o spectrum.png] [--no-plot] [--fmax HZ] [--dpi DPI] [--json]

Reads the series column p_NAME of a run whose scene has a [[probes]] entry
of kind "pressure" (--probe may be left out when the run has exactly one)
and the energy ledger, and reports over the rows with t >= T0 (--skip,
default 0; the thesis leaves out the first ~2 s of start-up, ch. 4 §3):

- the mean pressure and the RMS of its fluctuation,
  RMS = sqrt(mean((p - mean p)^2)), as tools/plot_pressure.py prints it
  (thesis Figs 4.3-4.5);
- the dominant frequency of the signal (thesis ch. 4 §6.2: 3.3 Hz in 2-D,
  2.3 Hz in 3-D): the highest peak above 0 Hz of the Welch power spectral
  density (scipy.signal.welch: Hann window, 50 % overlap, the mean of each
  segment removed). Segments hold a quarter of the rows by default (seven
  segments), or --segment seconds; the frequency resolution is
  1 / (segment length), and the peak is the bin nearest to the signal's
  frequency, within half of it. The spectrum is drawn to the PNG with the
  peak marked;
- the mean collisional dissipation rate, (dissipated(t_end) -
  dissipated(t0)) / (t_end - t0) with t0 the first row at or after T0
  (thesis Fig 4.5), in W (the ledger is in J for the spheres in 2-D as
  well, not per metre of depth: docs/output.md), and its normal and
  tangential parts where the run records them (hard spheres, eqs 2.27-2.29).

The spectrum needs uniformly spaced rows: a run whose time.series_interval
is not a multiple of time.dt has rows on the step grid at uneven spacing,
and is refused (interpolating onto a uniform grid would filter the signal
by an amount that depends on the jitter). The row at a run's last step,
when it is closer to the one before than the interval, is left out of the
spectrum only.

--json prints the numbers as one JSON object instead of the text lines.

Exit codes: 0 success, 2 bad input (missing file, not dpm output, no such
probe column, no rows after --skip, too few rows for a spectrum, unevenly
spaced rows, bad option), 1 anything unexpected.
"""
import argparse
import json
import os

# Let a running (or killed) simulation's file be read: dpm keeps it open for
# writing, and HDF5's file locking would otherwise refuse a second opener.
os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")

import numpy as np  # noqa: E402
import scipy.signal  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from dpm_output import (ToolError, decode, open_dpm, pressure_fluctuation, read_pressure_probe,  # noqa: E402
                        run_tool, save_figure)

PROG = "pressure_signal.py"
REQUIRED = ("series/count", "series/time")
MIN_SEGMENT_ROWS = 16  # the shortest Welch segment accepted (rows)
DEFAULT_SEGMENTS = 4   # default segment: a quarter of the rows, i.e. 7 half-overlapping segments
UNIFORM_TOLERANCE = 1e-6  # relative spread of the row spacing accepted as uniform


def uniform_rows(t, path):
    """(number of leading rows that are uniformly spaced, spacing): all
    rows, or all but a last row closer to the one before than the spacing
    (the row at a run's last step). ToolError when the spacing is uneven."""
    d = np.diff(t)
    m = len(t)
    if len(d) >= 2 and d[-1] < np.median(d[:-1]) * (1.0 - UNIFORM_TOLERANCE):
        d = d[:-1]
        m -= 1
    h = float(np.median(d))
    if not h > 0.0:
        raise ToolError(f"{path}: the series rows are not in increasing time (spacing {h:g} s)")
    if np.max(np.abs(d - h)) > UNIFORM_TOLERANCE * h:
        raise ToolError(f"{path}: the series rows are not uniformly spaced (spacing from {np.min(d):g} s to "
                        f"{np.max(d):g} s): the Welch spectrum needs a uniform sampling; run the scene with a "
                        "time.series_interval that is a multiple of time.dt")
    return m, (float(t[m - 1]) - float(t[0])) / (m - 1)


def welch_spectrum(p, h, nperseg):
    """(frequencies in Hz, PSD in Pa^2/Hz, segments) of the uniformly sampled
    p (spacing h s), Hann segments of nperseg rows with 50 % overlap."""
    noverlap = nperseg // 2
    f, psd = scipy.signal.welch(p, fs=1.0 / h, window="hann", nperseg=nperseg, noverlap=noverlap,
                                detrend="constant", scaling="density")
    segments = (len(p) - noverlap) // (nperseg - noverlap)
    return f, psd, segments


def dominant_frequency(f, psd):
    """Index of the highest PSD bin above 0 Hz, None when the signal has no
    fluctuation (every bin 0)."""
    if len(f) < 2 or not np.max(psd[1:]) > 0.0:
        return None
    return 1 + int(np.argmax(psd[1:]))


def dissipation_rates(f, path, rows, t):
    """(total, normal, tangential) mean dissipation rates in W between the
    first and the last of `rows` (indices of the series rows); the parts
    are None when the run does not record the split (soft spheres book
    only the total: docs/output.md)."""
    i, j = int(rows[0]), int(rows[-1])
    span = float(t[j]) - float(t[i])
    if "series/dissipated" not in f:
        raise ToolError(f"{path}: no series column dissipated; was it written by a different dpm version?")
    ends = {c: np.asarray(f["series/" + c][[i, j]], dtype=float)
            for c in ("dissipated", "dissipated_normal", "dissipated_tangential") if "series/" + c in f}
    total = float(ends["dissipated"][1] - ends["dissipated"][0])
    if "dissipated_normal" not in ends or "dissipated_tangential" not in ends:
        return total / span, None, None
    dn = float(ends["dissipated_normal"][1] - ends["dissipated_normal"][0])
    dt = float(ends["dissipated_tangential"][1] - ends["dissipated_tangential"][0])
    # hard spheres: dissipated = normal + tangential in every row, to round-off
    # of the cumulative sums; soft spheres leave both parts 0
    scale = max(float(np.max(np.abs(v))) for v in ends.values())
    if abs(dn + dt - total) > 1e-12 * scale + 1e-300 or (dn == 0.0 and dt == 0.0 and total != 0.0):
        return total / span, None, None
    return total / span, dn / span, dt / span


def analyse(path, probe=None, skip=0.0, segment=None):
    """The numbers of the module docstring for the dpm output file `path`:
    a dict with the probe's name, the mean and RMS of its pressure over the
    rows with t >= skip, the Welch spectrum (segments of `segment` s, None:
    a quarter of the rows) and its dominant frequency, and the mean
    dissipation rates. ToolError for input that gives none of them
    (tools/study.py computes its metrics with it)."""
    with open_dpm(path, REQUIRED) as f:
        probe, t, p = read_pressure_probe(f, path, probe)
        scene = decode(f.attrs["scene_name"]) if "scene_name" in f.attrs else os.path.basename(path)
        try:
            mean, rms, keep = pressure_fluctuation(t, p, skip)
        except ValueError:
            raise ToolError(f"--skip {skip:g} s leaves no row: the run's series ends at t = {t[-1]:g} s")
        rows = np.flatnonzero(keep)
        n = len(rows)
        where = f"{n} rows with t >= {skip:g} s (t = {t[rows[0]]:g} s to {t[rows[-1]]:g} s)"
        if not np.all(np.isfinite(p[rows])):
            raise ToolError(f"{path}: the probe column p_{probe} holds non-finite values in the "
                            f"{where}")
        need = DEFAULT_SEGMENTS * MIN_SEGMENT_ROWS
        too_few = ToolError(f"{path}: too few rows for a spectrum: {where}; the Welch spectrum needs at "
                            f"least {need} uniformly spaced rows (a longer run, a smaller --skip or a smaller "
                            "time.series_interval)")
        if n < need:
            raise too_few
        m, h = uniform_rows(t[rows], path)
        if m < need:
            raise too_few
        rate, rate_n, rate_t = dissipation_rates(f, path, rows, t)

    if segment is None:
        nperseg = m // DEFAULT_SEGMENTS
    else:
        nperseg = int(round(segment / h))
        if nperseg > m:
            raise ToolError(f"--segment {segment:g} s is longer than the analysed signal "
                            f"({m} rows of {h:g} s, {(m - 1) * h:g} s)")
        if nperseg < MIN_SEGMENT_ROWS:
            raise ToolError(f"--segment {segment:g} s holds {nperseg} rows of {h:g} s: a segment needs "
                            f"at least {MIN_SEGMENT_ROWS}")
    freq, psd, segments = welch_spectrum(p[rows[:m]], h, nperseg)
    k = dominant_frequency(freq, psd)
    f_peak = None if k is None else float(freq[k])
    return {"probe": probe, "scene": scene, "t": t, "rows": rows, "rows_n": n, "where": where,
            "mean": mean, "rms": rms, "m": m, "h": h, "nperseg": nperseg,
            "rate": rate, "rate_n": rate_n, "rate_t": rate_t,
            "freq": freq, "psd": psd, "segments": segments, "resolution": 1.0 / (nperseg * h), "k": k,
            "f_peak": f_peak, "periods": None if k is None else f_peak * nperseg * h}


def fmt(x, unit):
    return "n/a" if x is None else f"{x:.10g} {unit}"


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("file", help="dpm output file OUT/<scene-name>.h5")
    ap.add_argument("--probe", default=None, help="probe name (series column p_NAME); may be left out when the "
                    "run has one pressure probe")
    ap.add_argument("--skip", type=float, default=0.0, help="analyse the rows with t >= this time only (s, "
                    "default 0; the thesis leaves out ~2 s of start-up)")
    ap.add_argument("--segment", type=float, default=None, help="length of the Welch segments (s; default: a "
                    "quarter of the analysed time, seven segments); the frequency resolution is 1 / SEGMENT")
    ap.add_argument("-o", "--output", default=None, help="PNG of the spectrum to write (default: <file "
                    "stem>_psd_<probe>.png)")
    ap.add_argument("--no-plot", action="store_true", help="write no PNG")
    ap.add_argument("--fmax", type=float, default=None, help="upper end of the spectrum's frequency axis (Hz; "
                    "default: ten times the dominant frequency, at most the Nyquist frequency)")
    ap.add_argument("--dpi", type=int, default=150, help="resolution of the PNG (default 150)")
    ap.add_argument("--json", action="store_true", help="print the results as one JSON object")
    args = ap.parse_args(argv)
    if args.dpi < 10:
        ap.error("--dpi must be at least 10")
    if not np.isfinite(args.skip) or args.skip < 0:
        ap.error("--skip must be a time of 0 s or more")
    if args.segment is not None and not (np.isfinite(args.segment) and args.segment > 0):
        ap.error("--segment must be a time of more than 0 s")
    if args.fmax is not None and not (np.isfinite(args.fmax) and args.fmax > 0):
        ap.error("--fmax must be a frequency of more than 0 Hz")

    a = analyse(args.file, args.probe, args.skip, args.segment)
    args.probe = a["probe"]
    scene, t, rows, n, where = a["scene"], a["t"], a["rows"], a["rows_n"], a["where"]
    mean, rms, m, h, nperseg = a["mean"], a["rms"], a["m"], a["h"], a["nperseg"]
    rate, rate_n, rate_t = a["rate"], a["rate_n"], a["rate_t"]
    freq, psd, segments, resolution = a["freq"], a["psd"], a["segments"], a["resolution"]
    k, f_peak, periods = a["k"], a["f_peak"], a["periods"]

    out = None
    if not args.no_plot:
        out = args.output or f"{os.path.splitext(args.file)[0]}_psd_{args.probe}.png"
        nyquist = float(freq[-1])
        fmax = args.fmax or (min(nyquist, 10.0 * f_peak) if f_peak else nyquist)
        fig, ax = plt.subplots(figsize=(8, 4.5))
        shown = psd[1:] > 0
        ax.semilogy(freq[1:][shown], psd[1:][shown], color="tab:blue", linewidth=1.0, marker=".", markersize=3)
        if f_peak is not None:
            ax.axvline(f_peak, color="tab:red", linewidth=0.8, linestyle="--")
            ax.plot([f_peak], [psd[k]], "o", color="tab:red",
                    label=f"dominant {f_peak:.4g} Hz (resolution {resolution:.3g} Hz)")
            ax.legend(loc="upper right", fontsize=8)
        ax.set_xlim(0.0, fmax)
        if f_peak is not None:  # down to 1e-12 of the peak: round-off leaks below that
            ax.set_ylim(bottom=max(float(np.min(psd[1:][shown])), 1e-12 * float(psd[k])))
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("PSD of the pressure (Pa$^2$/Hz)")
        ax.set_title(f"{scene}: probe {args.probe}, Welch spectrum of t >= {args.skip:g} s "
                     f"({segments} segments of {nperseg * h:.4g} s); RMS {rms:.4g} Pa", fontsize=10)
        ax.grid(True, which="both", color="0.9", linewidth=0.5)
        save_figure(fig, out, args.dpi)

    if args.json:
        print(json.dumps({
            "file": args.file, "scene": scene, "probe": args.probe, "skip_s": args.skip,
            "t_start_s": float(t[rows[0]]), "t_end_s": float(t[rows[-1]]), "rows": n,
            "mean_pa": mean, "rms_pa": rms,
            "sampling_interval_s": h, "spectrum_rows": m, "segment_rows": nperseg, "segment_s": nperseg * h,
            "segments": segments, "frequency_resolution_hz": resolution, "dominant_frequency_hz": f_peak,
            "dissipation_rate_w": rate, "dissipation_rate_normal_w": rate_n,
            "dissipation_rate_tangential_w": rate_t, "spectrum_png": out}))
        return 0
    print(f"{PROG}: probe {args.probe}: {where}, mean {mean:.10g} Pa, RMS of the fluctuation {rms:.10g} Pa")
    left = "" if m == n else " (the last row, at the run's last step, left out)"
    print(f"{PROG}: Welch spectrum of {m} rows{left}, sampling interval {h:.6g} s: {segments} Hann segments of "
          f"{nperseg} rows ({nperseg * h:.6g} s), 50 % overlap; frequency resolution {resolution:.6g} Hz")
    if f_peak is None:
        print(f"{PROG}: dominant frequency n/a (the signal does not fluctuate)")
    else:
        print(f"{PROG}: dominant frequency {f_peak:.6g} Hz (+- {resolution / 2:.6g} Hz, half the resolution; "
              f"{periods:.3g} periods per segment)")
        if periods < 3:
            print(f"{PROG}: note: a segment holds fewer than 3 periods of the dominant frequency; a longer "
                  "--segment (or a longer run) resolves it better")
    split = (f" (normal {fmt(rate_n, 'W')}, tangential {fmt(rate_t, 'W')})" if rate_n is not None else
             " (normal/tangential split not recorded: soft spheres book only the total)")
    print(f"{PROG}: mean collisional dissipation rate {rate:.10g} W{split} over t = {t[rows[0]]:g} s to "
          f"{t[rows[-1]]:g} s")
    if out:
        print(f"{PROG}: wrote {out}")
    return 0


if __name__ == "__main__":
    run_tool(main, PROG)
