#!/usr/bin/python3
"""Write a small dpm-like output file with made-up time series of known
properties, for the tests of tools/pressure_signal.py
(tests/tools/test_tools.cpp).

    write_signal.py OUT.h5 --duration T --interval H [--mean P0]
                    [--sine AMP:FREQ ...] [--transient UNTIL:OFFSET:AMP:FREQ]
                    [--rate W] [--rate-before W] [--normal-fraction F]
                    [--probe NAME] [--jitter] [--final-row DT] [--spare N]

Rows at t = k H, k = 0 ... round(T / H) (as dpm writes them, docs/output.md
"Time-series columns"), then --spare rows of NaN past /series/count (the
fixed capacity). The probe column p_NAME holds P0 plus every --sine
AMP sin(2 pi FREQ t) and, for t < UNTIL, OFFSET + AMP sin(2 pi FREQ t) of
--transient (a start-up that --skip UNTIL removes). `dissipated` grows at
--rate W from t = UNTIL (at --rate-before W before it, default --rate);
with --normal-fraction F the columns dissipated_normal and
dissipated_tangential hold F and 1 - F of it (hard spheres), else 0 (soft
spheres). --jitter moves every odd row by 0.3 H (uneven rows);
--final-row DT adds a last row DT after the last one (a run's last step).
"""
import argparse

import numpy as np

import h5py


def pair(text, n):
    parts = [float(x) for x in text.split(":")]
    if len(parts) != n:
        raise argparse.ArgumentTypeError(f"'{text}' is not {n} numbers separated by ':'")
    return parts


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("file")
    ap.add_argument("--duration", type=float, required=True)
    ap.add_argument("--interval", type=float, required=True)
    ap.add_argument("--mean", type=float, default=1.0e5)
    ap.add_argument("--sine", type=lambda s: pair(s, 2), action="append", default=[])
    ap.add_argument("--transient", type=lambda s: pair(s, 4), default=None)
    ap.add_argument("--rate", type=float, default=0.0)
    ap.add_argument("--rate-before", type=float, default=None)
    ap.add_argument("--normal-fraction", type=float, default=None)
    ap.add_argument("--probe", default="mid")
    ap.add_argument("--jitter", action="store_true")
    ap.add_argument("--final-row", type=float, default=None)
    ap.add_argument("--spare", type=int, default=3)
    a = ap.parse_args()

    rows = int(round(a.duration / a.interval)) + 1
    t = np.arange(rows) * a.interval
    if a.jitter:
        t[1::2] += 0.3 * a.interval
    if a.final_row is not None:
        t = np.append(t, t[-1] + a.final_row)
    p = np.full_like(t, a.mean)
    for amp, freq in a.sine:
        p += amp * np.sin(2 * np.pi * freq * t)
    until = 0.0
    if a.transient is not None:
        until, offset, amp, freq = a.transient
        early = t < until - 1e-9 * a.interval
        p[early] += offset + amp * np.sin(2 * np.pi * freq * t[early])
    before = a.rate if a.rate_before is None else a.rate_before
    dissipated = np.where(t < until, before * t, before * until + a.rate * (t - until))

    n = len(t)
    cap = n + a.spare
    with h5py.File(a.file, "w") as f:
        f.attrs["format"] = np.bytes_("dpm-1")
        f.attrs["scene_name"] = np.bytes_("synthetic")
        f.attrs["dimension"] = np.int64(2)
        f.create_dataset("series/count", data=np.array([n], dtype=np.int64))

        def column(name, values):
            full = np.full(cap, np.nan)
            full[:n] = values
            f.create_dataset("series/" + name, data=full)

        column("time", t)
        column("p_" + a.probe, p)
        column("dissipated", dissipated)
        frac = a.normal_fraction
        column("dissipated_normal", 0.0 * dissipated if frac is None else frac * dissipated)
        column("dissipated_tangential", 0.0 * dissipated if frac is None else (1.0 - frac) * dissipated)


if __name__ == "__main__":
    main()
