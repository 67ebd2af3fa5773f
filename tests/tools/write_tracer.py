#!/usr/bin/python3
"""Write a small dpm-like output file of one tracer on a circle and the
tracking statistics of that trajectory, for the tests of
tools/plot_pept.py (tests/tools/test_tools.cpp).

    write_tracer.py OUT.h5 --radius R --centre X Y --speed V --samples M
                    [--region X0 X1 Y0 Y1] [--cells NX NY] [--bins B]
                    [--speed-max S] [--id K] [--spare N]

/tracers (docs/output.md, "Tracers"): one tracer of id K (default 3) going
once round the circle of radius R about (X, Y) at the speed V,
anticlockwise: M samples at t = k dt, dt = 2 pi R / (V M), at the angles
theta_k = 2 pi (k + 0.5) / M, position (X + R cos theta_k, Y + R sin
theta_k), velocity V (-sin theta_k, cos theta_k); then --spare rows (default
3) of NaN past /tracers/count (the fixed capacity).

/statistics/pept, kind = "tracking" (docs/output.md, "Statistics"), on the
NX x NY grid (default 4 x 4) over the region (default [0, 0.1, 0, 0.1]) with
B speed bins (default 40) over [0, S] (default 1 m/s): the maps of the
continuous circle, exact, which the sampled trajectory's maps approach to
O(1/M). The circle's crossings with the grid lines x = X0 + i dx and y = Y0
+ j dy cut it into arcs, each in one cell (that of its midpoint, binned as
dpm bins a particle: docs/output.md): a cell's occupancy is the arc angle in
it / 2 pi; its velocity the arc-length-weighted mean over its arcs of
the arc mean V ((cos b - cos a), (sin b - sin a)) / (b - a) of the arc [a,
b]; its mean speed V; particle_samples = occupancy x M. The speed histogram
holds M x (the circle's share in the region), rounded, in the bin of V (in
speed_above when V >= S); speed_mean V, speed_std 0; samples M, tracked 1,
ids [K]; sample_times [0, (M - 1) dt]; attributes start 0, interval dt.
Choose V inside a speed bin, not on its edge: the sampled speeds scatter
about V by rounding.
Root attributes: format "dpm-1", scene_name "circle", dimension 2, domain
[X1, Y1].
"""
import argparse

import numpy as np

import h5py


def cell(v, lo, hi, n):
    """The cell along one axis as dpm bins a centre (the upper edge in the
    last cell), -1 outside."""
    if not lo <= v <= hi:
        return -1
    return n - 1 if v == hi else min(int((v - lo) * (n / (hi - lo))), n - 1)


def crossings(c, R, lines, cosine):
    """The angles in [0, 2 pi) where the circle about c of radius R meets the
    lines x = l (cosine) or y = l."""
    out = []
    for g in lines:
        s = (g - c) / R
        if abs(s) > 1.0:
            continue
        if cosine:
            a = np.arccos(s)
            out += [a, -a]
        else:
            a = np.arcsin(s)
            out += [a, np.pi - a]
    return [a % (2 * np.pi) for a in out]


def arc_maps(R, cx, cy, V, region, nx, ny):
    """(occupancy [ny, nx], velocity [ny, nx, 2]) of the continuous circle."""
    x0, x1, y0, y1 = region
    xs = x0 + np.arange(nx + 1) * (x1 - x0) / nx
    ys = y0 + np.arange(ny + 1) * (y1 - y0) / ny
    angles = np.unique(np.array([0.0, 2 * np.pi] + crossings(cx, R, xs, True) + crossings(cy, R, ys, False)))
    occ = np.zeros((ny, nx))
    vsum = np.zeros((ny, nx, 2))
    for a, b in zip(angles[:-1], angles[1:]):
        if b - a <= 0.0:
            continue
        m = 0.5 * (a + b)
        i = cell(cx + R * np.cos(m), x0, x1, nx)
        j = cell(cy + R * np.sin(m), y0, y1, ny)
        if i < 0 or j < 0:
            continue
        occ[j, i] += (b - a) / (2 * np.pi)
        vsum[j, i] += V * np.array([np.cos(b) - np.cos(a), np.sin(b) - np.sin(a)])  # (b - a) x the arc mean
    arc = occ * 2 * np.pi
    with np.errstate(invalid="ignore", divide="ignore"):
        vel = np.where(arc[..., None] > 0, vsum / arc[..., None], np.nan)
    return occ, vel


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("file")
    ap.add_argument("--radius", type=float, required=True)
    ap.add_argument("--centre", type=float, nargs=2, required=True, metavar=("X", "Y"))
    ap.add_argument("--speed", type=float, required=True)
    ap.add_argument("--samples", type=int, required=True)
    ap.add_argument("--region", type=float, nargs=4, default=[0.0, 0.1, 0.0, 0.1], metavar=("X0", "X1", "Y0", "Y1"))
    ap.add_argument("--cells", type=int, nargs=2, default=[4, 4], metavar=("NX", "NY"))
    ap.add_argument("--bins", type=int, default=40)
    ap.add_argument("--speed-max", type=float, default=1.0)
    ap.add_argument("--id", type=int, default=3)
    ap.add_argument("--spare", type=int, default=3)
    a = ap.parse_args()

    R, (cx, cy), V, M = a.radius, a.centre, a.speed, a.samples
    nx, ny = a.cells
    B, S = a.bins, a.speed_max
    dt = 2 * np.pi * R / (V * M)
    theta = 2 * np.pi * (np.arange(M) + 0.5) / M
    cap = M + a.spare
    t = np.full(cap, np.nan)
    t[:M] = np.arange(M) * dt
    pos = np.full((cap, 1, 2), np.nan)
    pos[:M, 0, 0] = cx + R * np.cos(theta)
    pos[:M, 0, 1] = cy + R * np.sin(theta)
    vel = np.full((cap, 1, 2), np.nan)
    vel[:M, 0, 0] = -V * np.sin(theta)
    vel[:M, 0, 1] = V * np.cos(theta)

    occ, v = arc_maps(R, cx, cy, V, a.region, nx, ny)
    inside = int(round(M * occ.sum()))
    hist = np.zeros(B, dtype=np.int64)
    above = 0
    b = V * (B / S)
    if b < B:
        hist[int(b)] = inside
    else:
        above = inside
    with h5py.File(a.file, "w") as f:
        f.attrs["format"] = np.bytes_("dpm-1")
        f.attrs["scene_name"] = np.bytes_("circle")
        f.attrs["dimension"] = np.int64(2)
        f.attrs["domain"] = np.array([a.region[1], a.region[3]])
        g = f.create_group("tracers")
        g.attrs["interval"] = np.array([dt])
        g.attrs["start"] = np.array([0.0])
        g.create_dataset("count", data=np.array([M], dtype=np.int64))
        g.create_dataset("id", data=np.array([a.id], dtype=np.int64))
        g.create_dataset("time", data=t)
        g.create_dataset("position", data=pos)
        g.create_dataset("velocity", data=vel)
        g = f.create_group("statistics/pept")
        g.attrs["kind"] = np.bytes_("tracking")
        g.attrs["region"] = np.array(a.region, dtype=float)
        g.attrs["speed_max"] = np.array([S])
        g.attrs["start"] = np.array([0.0])
        g.attrs["interval"] = np.array([dt])
        g.create_dataset("samples", data=np.array([M], dtype=np.int64))
        g.create_dataset("sample_times", data=np.array([0.0, (M - 1) * dt]))
        g.create_dataset("occupancy", data=occ)
        g.create_dataset("particle_samples", data=occ * M)
        g.create_dataset("velocity", data=v)
        g.create_dataset("mean_speed", data=np.where(occ > 0, V, np.nan))
        g.create_dataset("speed_histogram", data=hist)
        g.create_dataset("speed_bin_edges", data=S * np.arange(B + 1) / B)
        g.create_dataset("speed_above", data=np.array([above], dtype=np.int64))
        g.create_dataset("speed_mean", data=np.array([V if inside > 0 else np.nan]))
        g.create_dataset("speed_std", data=np.array([0.0 if inside > 0 else np.nan]))
        g.create_dataset("tracked", data=np.array([1], dtype=np.int64))
        g.create_dataset("ids", data=np.array([a.id], dtype=np.int64))


if __name__ == "__main__":
    main()
