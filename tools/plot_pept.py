#!/usr/bin/python3
"""Draw and report the particle-tracking (PEPT) analysis of a bubbling bed
(thesis ch. 8 §4, Figs 8.4-8.6; cases/pept_bed.toml).

    tools/plot_pept.py RUN.h5 [IDEAL.h5] [--stats NAME] [--tracer ID]
                       [--experiment-mean V] [-o fig.png] [--dpi DPI]

RUN.h5 is the run with the measured collision parameters, IDEAL.h5 (optional)
the run with ideal collisions (e = 1, mu = 0; the thesis' right-hand
panels). Per file a column of panels from its [[statistics]] entry
kind = "tracking" --stats (default: the first; docs/scenes.md, docs/output.md
"Statistics"): the velocity map (the mean velocity of each cell at its
centre, Fig 8.4; the cells with at least 1 % of the fullest cell's samples,
the same scale in every column, the 95th percentile of the runs' drawn
cells' speeds one cell long), the occupancy map (Fig 8.5) and the speed histogram
as a probability density on a logarithmic axis (samples per bin / (all
samples in the region x bin width), Fig 8.6) with the experiment's mean speed (--experiment-mean,
default 0.15 m/s, thesis ch. 8 §4) and the run's marked. Samples at or
above the entry's speed_max are not in the bins (`speed_above`): the
panel's title gives their share.

--tracer ID: the trajectory of the tracer ID in the first file's /tracers
(docs/scenes.md, [tracers]), binned by trajectory_maps() on the entry's
grid and speed bins as the in-run statistic bins its samples (a sample
adds to the cell of its centre; one at x = x1 or y = y1 to the last
column or row; one outside the region to no cell, but to the occupancy's
denominator, the trajectory's samples, as the statistic divides by samples
x tracked), drawn as an extra column: the maps of one tracer, as a PEPT
experiment makes them (thesis ch. 8 §3). The tracer's sample times need
not coincide with the statistic's: the tracer samples with start <= t <=
the entry's last sample time (its `start` attribute and sample_times[1])
are used.

Prints, per file (label: its scene name, or the second file's stem when
both have the same) and for the tracer (label: "tracer ID"):
    LABEL: N samples of K particles, t = A to B s
      speed mean M m/s, std S m/s; above 0.4 m/s: F of the samples; fastest bin with samples: LO-HI m/s
      occupancy: walls W, centre C
      vertical velocity by column (m/s): V0 V1 ...
      upper quarter of the bed, vertical velocity by column (m/s): V0 V1 ...
      circulation: rising in the centre and descending at the walls: yes|no
and for the tracer then
      against the ensemble: occupancy distance D, speed mean T against E m/s, velocity rms difference R m/s

- "above 0.4 m/s": the share of the region's samples at or above 0.4 m/s,
  the tail of the speed histograms the thesis compares (ch. 8 §4), from
  the bins (a bin that 0.4 m/s splits counts in proportion) and
  speed_above (with speed_max below 0.4 m/s all of them: an upper bound).
  "fastest bin": the fastest bin holding a sample, "SPEED_MAX-inf" when
  a sample is at or above speed_max, "none" without a sample in the region.
- The bed rows: the rows whose summed occupancy is at least 1 % of the
  largest row's. "walls" and "centre": the mean occupancy per cell over
  the bed rows of the columns whose centres lie in the outer fifth of the
  region's width on each side (at least the first and the last column) and
  in its central fifth (at least the middle column, or the middle two).
- Vertical velocity by column: the occupancy-weighted mean of the cells'
  vertical velocity over the bed rows (the number-weighted mean of the
  column's samples), NaN for a column without one; the upper quarter: the
  same over the highest quarter of the bed rows (at least one).
- Circulation: "yes" when, over the bed rows, the central fifth's mean
  vertical velocity is positive and each outer fifth's negative (the
  thesis' rising centre and descending walls, Fig 8.4).
- Against the ensemble: the total-variation distance 0.5 sum |o_t - o_e|
  of the two occupancy maps, each normalised to sum 1 over the region's
  cells; the two speed means; the rms difference of the velocity vectors
  over the cells both visited, weighted by the mean of the two normalised
  occupancies.

Writes the figure to -o (default: <first file stem>_pept.png) and prints
"wrote PATH".

Exit codes: 0 success, 2 bad input (missing file, not dpm output, no
tracking statistics entry or no such entry, an entry without samples,
--tracer without /tracers or with an unknown id, bad option).
"""
import argparse
import os

from dpm_output import ToolError, decode, open_dpm, run_tool, save_figure, statistics_entries

import numpy as np  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PROG = "plot_pept.py"
# the speed above which the thesis compares the tails of the histograms (ch. 8 §4)
FAST = 0.4
# a bed row holds at least this share of the fullest row's occupancy
BED_ROW = 0.01
# the velocity map draws the cells with at least this share of the fullest cell's samples
ARROW_CELLS = 0.01


def first(value):
    return np.asarray(value).reshape(-1)[0]


def cell_index(v, lo, hi, n):
    """The cell along one axis of each coordinate in v, as the in-run
    statistic bins them (docs/output.md: the upper edge belongs to the last
    cell); -1 outside [lo, hi] (and for NaN)."""
    v = np.asarray(v, dtype=float)
    k = np.full(v.shape, -1, dtype=np.int64)
    inside = (v >= lo) & (v < hi)
    k[inside] = np.minimum(((v[inside] - lo) * (n / (hi - lo))).astype(np.int64), n - 1)
    k[v == hi] = n - 1
    return k


def trajectory_maps(pos, vel, region, nx, ny, bins, speed_max):
    """The maps of a "tracking" statistic (docs/output.md) of one trajectory:
    pos, vel [T, D] its samples' positions and velocities, region [x0, x1,
    y0, y1], an nx x ny grid, `bins` speed bins over [0, speed_max]. Each
    sample adds to the cell of its centre (x, y: the first two components),
    its speed (all D components) to the histogram; a sample outside the
    region to neither, but to the occupancy's denominator (the T samples:
    the in-run statistic divides by samples x tracked, here 1). Returns a
    dict: occupancy, particle_samples, mean_speed [ny, nx], velocity [ny,
    nx, 2] (NaN in a cell without a sample), speed_histogram [bins],
    speed_above, speed_mean, speed_std (over the samples in the region; NaN
    without one) and samples (T)."""
    pos = np.asarray(pos, dtype=float)
    vel = np.asarray(vel, dtype=float)
    T = pos.shape[0]
    x0, x1, y0, y1 = (float(r) for r in region)
    ix = cell_index(pos[:, 0], x0, x1, nx)
    iy = cell_index(pos[:, 1], y0, y1, ny)
    ok = (ix >= 0) & (iy >= 0)
    c = (iy * nx + ix)[ok]
    v = vel[ok]
    v2 = np.sum(v ** 2, axis=1)
    speed = np.sqrt(v2)
    C = nx * ny
    count = np.bincount(c, minlength=C).astype(float)
    sx = np.bincount(c, weights=v[:, 0], minlength=C)
    sy = np.bincount(c, weights=v[:, 1], minlength=C)
    ss = np.bincount(c, weights=speed, minlength=C)
    b = speed * (bins / speed_max)
    slot = np.where(b < bins, np.floor(np.where(b < bins, b, 0.0)).astype(np.int64), bins)
    hist = np.bincount(slot, minlength=bins + 1)
    visited = count > 0
    per = np.where(visited, count, 1.0)
    velocity = np.stack([np.where(visited, sx / per, np.nan), np.where(visited, sy / per, np.nan)], axis=-1)
    all_ = float(count.sum())
    mean = float(speed.sum() / all_) if all_ > 0 else float("nan")
    sd = float(np.sqrt(max(0.0, v2.sum() / all_ - mean * mean))) if all_ > 0 else float("nan")
    return {"occupancy": (count / max(T, 1)).reshape(ny, nx),
            "particle_samples": count.reshape(ny, nx),
            "velocity": velocity.reshape(ny, nx, 2),
            "mean_speed": np.where(visited, ss / per, np.nan).reshape(ny, nx),
            "speed_histogram": hist[:bins].astype(np.int64), "speed_above": int(hist[bins]),
            "speed_mean": mean, "speed_std": sd, "samples": int(T)}


def tracking_names(f, path):
    """A ToolError's text naming the statistics entries the file has."""
    if "statistics" not in f:
        return (f"{path}: has no [[statistics]] entry (no /statistics); the maps need one of kind = \"tracking\" "
                "(docs/scenes.md)")
    have = [f"{n} ({decode(f['statistics/' + n].attrs.get('kind', b'eulerian'))})" for n in f["statistics"].keys()]
    return (f"{path}: has no tracking statistics entry ([[statistics]] kind = \"tracking\"); its entries: "
            + (", ".join(have) if have else "none"))


def read_entry(f, path, name):
    """The tracking entry `name` (None: the first) of the open file f."""
    names = statistics_entries(f, "tracking")
    if not names:
        raise ToolError(tracking_names(f, path))
    if name is None:
        name = names[0]
    elif name not in names:
        raise ToolError(f"{path}: no tracking statistics entry '{name}' (has: {', '.join(names)})")
    g = f["statistics/" + name]
    samples = int(first(g["samples"]))
    if samples <= 0:
        raise ToolError(f"{path}: the tracking statistics entry '{name}' holds no sample yet (samples = 0)")
    occ = np.asarray(g["occupancy"], dtype=float)
    ny, nx = occ.shape
    hist = np.asarray(g["speed_histogram"], dtype=np.int64)
    return {"name": name, "samples": samples, "tracked": int(first(g["tracked"])),
            "times": np.asarray(g["sample_times"], dtype=float),
            "start": float(first(g.attrs["start"])) if "start" in g.attrs else float(first(g["sample_times"])),
            "region": np.asarray(g.attrs["region"], dtype=float), "nx": nx, "ny": ny, "bins": len(hist),
            "speed_max": float(first(g.attrs["speed_max"])),
            "edges": np.asarray(g["speed_bin_edges"], dtype=float),
            "occupancy": occ, "particle_samples": np.asarray(g["particle_samples"], dtype=float),
            "velocity": np.asarray(g["velocity"], dtype=float),
            "mean_speed": np.asarray(g["mean_speed"], dtype=float),
            "speed_histogram": hist, "speed_above": int(first(g["speed_above"])),
            "speed_mean": float(first(g["speed_mean"])), "speed_std": float(first(g["speed_std"]))}


def read_run(path, name):
    with open_dpm(path, ()) as f:
        run = read_entry(f, path, name)
        run["label"] = decode(f.attrs["scene_name"]) if "scene_name" in f.attrs else \
            os.path.splitext(os.path.basename(path))[0]
        run["path"] = path
    return run


def read_tracer(path, run, tid):
    """The maps of tracer `tid` of the file's /tracers on the grid of the
    tracking entry `run`, from its samples in [start, last sample time]."""
    with open_dpm(path, ()) as f:
        if "tracers" not in f:
            raise ToolError(f"{path}: holds no /tracers (the scene has no [tracers]); --tracer needs them")
        g = f["tracers"]
        ids = np.asarray(g["id"], dtype=np.int64)
        where = np.nonzero(ids == tid)[0]
        if len(where) == 0:
            raise ToolError(f"{path}: no tracer of id {tid} in /tracers (its ids: "
                            f"{', '.join(str(i) for i in ids) if len(ids) else 'none'})")
        k = int(where[0])
        n = min(int(first(g["count"])), g["time"].shape[0])
        if n <= 0:
            raise ToolError(f"{path}: /tracers holds no sample yet (count = 0)")
        t = np.asarray(g["time"][:n], dtype=float)
        pos = np.asarray(g["position"][:n, k, :], dtype=float)
        vel = np.asarray(g["velocity"][:n, k, :], dtype=float)
    lo, hi = run["start"], float(run["times"][1])
    tol = 1e-9 * max(1.0, abs(hi))
    keep = (t >= lo - tol) & (t <= hi + tol)
    if not np.any(keep):
        raise ToolError(f"{path}: tracer {tid} has no sample in the time of statistics entry '{run['name']}' "
                        f"(t = {lo:g} to {hi:g} s; its samples: t = {t[0]:g} to {t[-1]:g} s)")
    m = trajectory_maps(pos[keep], vel[keep], run["region"], run["nx"], run["ny"], run["bins"], run["speed_max"])
    m.update({"label": f"tracer {tid}", "tracked": 1, "times": np.array([t[keep][0], t[keep][-1]]),
              "region": run["region"], "nx": run["nx"], "ny": run["ny"], "bins": run["bins"],
              "speed_max": run["speed_max"], "edges": run["edges"], "name": run["name"]})
    return m


def columns(nx):
    """(left, centre, right) column indices: the columns whose centres lie
    in the outer fifth of the width on each side (at least the first and
    the last) and in the central fifth (at least the middle one or two)."""
    s = (np.arange(nx) + 0.5) / nx  # centres as a share of the width
    left = np.nonzero(s < 0.2)[0]
    right = np.nonzero(s > 0.8)[0]
    centre = np.nonzero((s >= 0.4) & (s <= 0.6))[0]
    if len(left) == 0:
        left = np.array([0])
    if len(right) == 0:
        right = np.array([nx - 1])
    if len(centre) == 0:
        centre = np.array(sorted({(nx - 1) // 2, nx // 2}))
    return left, centre, right


def weighted(occ, vy, rows, cols):
    """The occupancy-weighted mean of vy over the cells rows x cols; NaN
    where they hold no sample."""
    w = occ[np.ix_(rows, cols)]
    v = vy[np.ix_(rows, cols)]
    total = w.sum()
    return float(np.sum(np.where(w > 0, w * np.where(w > 0, v, 0.0), 0.0)) / total) if total > 0 else float("nan")


def summary(m):
    """The bed's occupancy and vertical velocity figures of the report."""
    occ = np.nan_to_num(np.asarray(m["occupancy"], dtype=float))
    vy = np.asarray(m["velocity"], dtype=float)[:, :, 1]
    ny, nx = occ.shape
    rowsum = occ.sum(axis=1)
    rows = np.nonzero(rowsum >= BED_ROW * rowsum.max())[0] if rowsum.max() > 0 else np.array([], dtype=int)
    left, centre, right = columns(nx)
    out = {"rows": rows}
    walls = np.concatenate([left, right])
    if len(rows):
        out["walls"] = float(occ[np.ix_(rows, walls)].mean())
        out["centre"] = float(occ[np.ix_(rows, centre)].mean())
        upper = rows[-max(1, int(len(rows) / 4.0 + 0.5)):]
    else:
        out["walls"] = out["centre"] = float("nan")
        upper = rows
    out["by_column"] = [weighted(occ, vy, rows, [i]) for i in range(nx)]
    out["upper"] = [weighted(occ, vy, upper, [i]) for i in range(nx)]
    vc, vl, vr = (weighted(occ, vy, rows, cols) for cols in (centre, left, right))
    out["circulation"] = vc > 0 and vl < 0 and vr < 0
    return out


def fast_fraction(m):
    """The share of the region's samples at or above FAST m/s."""
    hist = np.asarray(m["speed_histogram"], dtype=float)
    edges = np.asarray(m["edges"], dtype=float)
    total = hist.sum() + m["speed_above"]
    if total <= 0:
        return float("nan")
    share = np.clip((edges[1:] - FAST) / (edges[1:] - edges[:-1]), 0.0, 1.0)
    share[np.isclose(edges[:-1], FAST, rtol=1e-9, atol=1e-12) | (edges[:-1] >= FAST)] = 1.0
    return float((np.sum(hist * share) + m["speed_above"]) / total)


def fastest_bin(m):
    if m["speed_above"] > 0:
        return f"{m['speed_max']:.6g}-inf"
    full = np.nonzero(np.asarray(m["speed_histogram"]) > 0)[0]
    if len(full) == 0:
        return "none"
    b = int(full[-1])
    return f"{m['edges'][b]:.6g}-{m['edges'][b + 1]:.6g}"


def fmt(values):
    return " ".join(f"{v:.6g}" for v in values)


def report(m):
    s = summary(m)
    print(f"{m['label']}: {m['samples']} samples of {m['tracked']} particles, t = {m['times'][0]:.6g} to "
          f"{m['times'][1]:.6g} s")
    print(f"  speed mean {m['speed_mean']:.6g} m/s, std {m['speed_std']:.6g} m/s; above {FAST:g} m/s: "
          f"{fast_fraction(m):.6g} of the samples; fastest bin with samples: {fastest_bin(m)} m/s")
    print(f"  occupancy: walls {s['walls']:.6g}, centre {s['centre']:.6g}")
    print(f"  vertical velocity by column (m/s): {fmt(s['by_column'])}")
    print(f"  upper quarter of the bed, vertical velocity by column (m/s): {fmt(s['upper'])}")
    print(f"  circulation: rising in the centre and descending at the walls: {'yes' if s['circulation'] else 'no'}")


def compare(tr, ens):
    """(occupancy distance, velocity rms difference) of the tracer's maps
    against the ensemble's."""
    ot = np.nan_to_num(np.asarray(tr["occupancy"], dtype=float))
    oe = np.nan_to_num(np.asarray(ens["occupancy"], dtype=float))
    st, se = ot.sum(), oe.sum()
    if st <= 0 or se <= 0:
        return float("nan"), float("nan")
    ot, oe = ot / st, oe / se
    distance = 0.5 * float(np.abs(ot - oe).sum())
    both = (np.asarray(tr["particle_samples"]) > 0) & (np.asarray(ens["particle_samples"]) > 0)
    both &= np.all(np.isfinite(tr["velocity"]), axis=-1) & np.all(np.isfinite(ens["velocity"]), axis=-1)
    w = 0.5 * (ot + oe)[both]
    if not np.any(both) or w.sum() <= 0:
        return distance, float("nan")
    d2 = np.sum((np.asarray(tr["velocity"])[both] - np.asarray(ens["velocity"])[both]) ** 2, axis=-1)
    return distance, float(np.sqrt(np.sum(w * d2) / w.sum()))


def nice(v):
    """A round value (1, 2 or 5 x 10^k) not above v > 0."""
    e = np.floor(np.log10(v))
    for k in (5.0, 2.0, 1.0):
        if k * 10 ** e <= v:
            return k * 10 ** e
    return 10 ** e


def draw(cols, experiment_mean, ensembles):
    """The figure of the columns `cols`, the first `ensembles` of them runs'
    tracking entries (their arrows set the scale of every map), the rest
    a tracer's."""
    reg = cols[0]["region"]
    W, H = reg[1] - reg[0], reg[3] - reg[2]
    panel_w = 3.4
    map_h = float(np.clip(0.8 * panel_w * H / W, 2.2, 6.5))
    fig = plt.figure(figsize=(panel_w * len(cols), 2 * map_h + 2.8), layout="constrained")
    grid = fig.add_gridspec(3, len(cols), height_ratios=[map_h, map_h, 2.4])
    # the arrows: cells with at least ARROW_CELLS of the column's fullest
    # cell's samples (the bed, not the few samples of its splashes), the
    # 95th percentile of their speeds over the runs' columns (not a tracer's
    # noisier map) drawn one cell long
    drawn = [(np.asarray(c["particle_samples"]) >= ARROW_CELLS * np.max(c["particle_samples"]))
             & np.all(np.isfinite(c["velocity"]), axis=-1) for c in cols]
    speeds = np.concatenate([np.hypot(c["velocity"][..., 0], c["velocity"][..., 1])[d]
                             for c, d in zip(cols[:ensembles], drawn[:ensembles])])
    vmax = float(np.percentile(speeds, 95)) if speeds.size else 0.0
    ref = nice(vmax) if vmax > 0 else 0.1
    occ_max = max(float(np.nanmax(c["occupancy"])) for c in cols[:ensembles])  # (a tracer's cells beyond: the top colour)
    for k, c in enumerate(cols):
        r = c["region"]
        nx, ny = c["nx"], c["ny"]
        dx, dy = (r[1] - r[0]) / nx, (r[3] - r[2]) / ny
        xc = r[0] + (np.arange(nx) + 0.5) * dx
        yc = r[2] + (np.arange(ny) + 0.5) * dy
        X, Y = np.meshgrid(xc, yc)
        u, v = c["velocity"][..., 0], c["velocity"][..., 1]
        seen = drawn[k]
        ax = fig.add_subplot(grid[0, k])
        scale = (vmax if vmax > 0 else 1.0) / min(dx, dy)  # the same scale in every column
        q = ax.quiver(X[seen], Y[seen], u[seen], v[seen], angles="xy", scale_units="xy", scale=scale,
                      width=0.006, color="k")
        ax.quiverkey(q, 0.75, 1.02, ref, f"{ref:g} m/s", labelpos="E", coordinates="axes",
                     fontproperties={"size": 8})
        ax.set_xlim(r[0], r[1])
        ax.set_ylim(r[2], r[3])
        ax.set_aspect("equal")
        ax.set_ylabel("height (m)")
        ax.set_title(f"{c['label']}\nvelocity (Fig 8.4)", fontsize=9, loc="left")
        ax = fig.add_subplot(grid[1, k])
        mesh = ax.pcolormesh(np.linspace(r[0], r[1], nx + 1), np.linspace(r[2], r[3], ny + 1), c["occupancy"],
                             vmin=0.0, vmax=occ_max if occ_max > 0 else 1.0, cmap="viridis", shading="flat")
        fig.colorbar(mesh, ax=ax, fraction=0.06, pad=0.02)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("height (m)")
        ax.set_title("occupancy (Fig 8.5): share of the samples", fontsize=9)
        ax = fig.add_subplot(grid[2, k])
        hist = np.asarray(c["speed_histogram"], dtype=float)
        edges = np.asarray(c["edges"], dtype=float)
        total = hist.sum() + c["speed_above"]
        pdf = hist / (total * np.diff(edges)) if total > 0 else np.zeros_like(hist)
        ax.stairs(pdf, edges, color="k")
        ax.axvline(experiment_mean, color="tab:red", linestyle="--", linewidth=1.0,
                   label=f"experiment mean {experiment_mean:.3g} m/s")
        if np.isfinite(c["speed_mean"]):
            ax.axvline(c["speed_mean"], color="tab:blue", linestyle="-", linewidth=1.0,
                       label=f"mean {c['speed_mean']:.3g} m/s")
        ax.set_yscale("log")  # the tail of the fast samples (the bubbles' wakes, thesis ch. 8 §4)
        ax.set_xlabel("speed (m/s)")
        ax.set_ylabel("probability density (1/(m/s))")
        ax.legend(fontsize=7)
        above = c["speed_above"] / total if total > 0 else 0.0
        ax.set_title(f"speeds (Fig 8.6)\n{above:.3g} of the samples >= {c['speed_max']:g} m/s, not drawn",
                     fontsize=8)
    fig.suptitle(f"tracking statistics '{cols[0]['name']}' (thesis ch. 8 §4)", fontsize=11)
    return fig


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="+", metavar="FILE",
                    help="dpm output files: the measured-parameter run, optionally the ideal-collision run")
    ap.add_argument("--stats", default=None,
                    help="the [[statistics]] entry of kind \"tracking\" (default: each file's first)")
    ap.add_argument("--tracer", type=int, default=None,
                    help="also the maps of this tracer id of the first file's /tracers, against the ensemble")
    ap.add_argument("--experiment-mean", type=float, default=0.15,
                    help="the experiment's mean speed, m/s (default 0.15, thesis ch. 8 §4)")
    ap.add_argument("-o", "--output", default=None, help="PNG to write (default: <first file stem>_pept.png)")
    ap.add_argument("--dpi", type=int, default=120, help="resolution of the PNG (default 120)")
    args = ap.parse_args(argv)
    if len(args.files) > 2:
        ap.error("give one or two files: the measured-parameter run and optionally the ideal-collision run")
    if args.dpi < 10:
        ap.error("--dpi must be at least 10")
    if not (np.isfinite(args.experiment_mean) and args.experiment_mean >= 0):
        ap.error("--experiment-mean must be a speed of at least 0 m/s")

    runs = [read_run(p, args.stats) for p in args.files]
    if len(runs) == 2 and runs[1]["label"] == runs[0]["label"]:
        runs[1]["label"] = os.path.splitext(os.path.basename(runs[1]["path"]))[0]
    tracer = read_tracer(args.files[0], runs[0], args.tracer) if args.tracer is not None else None
    for run in runs:
        report(run)
    if tracer is not None:
        report(tracer)
        distance, rms = compare(tracer, runs[0])
        print(f"  against the ensemble: occupancy distance {distance:.6g}, speed mean {tracer['speed_mean']:.6g} "
              f"against {runs[0]['speed_mean']:.6g} m/s, velocity rms difference {rms:.6g} m/s")

    fig = draw(runs + ([tracer] if tracer is not None else []), args.experiment_mean, len(runs))
    out = args.output or os.path.splitext(args.files[0])[0] + "_pept.png"
    save_figure(fig, out, args.dpi, tight=False)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    run_tool(main, PROG)
