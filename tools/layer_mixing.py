#!/usr/bin/python3
"""How far the coloured layers of a run have mixed (thesis Fig 4.1, 4.11).

    tools/layer_mixing.py OUT.h5 [--layers N] [--time T ...] [--json]

The particles are split into N layers of equal count by their height in
snapshot 0 (the colours of plot_snapshot.py --color-by layer), and again by
their height in each later snapshot (particles matched by id; ties in
height are broken by id). For each snapshot the tool prints

  persistence P  the fraction of particles in the same layer as at t = 0:
                 1 while the layers are intact, 1/N on average when the
                 heights are shuffled at random;
  mixing M       (1 - P) / (1 - 1/N): 0 intact, about 1 fully mixed.

In a run whose particle count varies (particles fed in and removed), P
and M of a snapshot are taken over the particles present both in it and
in snapshot 0: both layerings, at t = 0 and in the snapshot, are of
those particles alone, so that removing particles does not by itself
lower P. Particles that entered after t = 0 take no part; the particles
counted are printed with each snapshot. A snapshot that shares fewer
particles with snapshot 0 than there are layers is an error (exit 2).

Without --time every snapshot is listed; --time takes the snapshots nearest
to the given times (seconds, or `last`). --json prints one JSON object
instead of the table.

Exit codes: 0 success, 2 bad input (missing file, not dpm output, time
outside the run, bad option), 1 anything unexpected.
"""
import argparse
import json

import numpy as np

from dpm_output import ToolError, open_dpm, pick_snapshot, run_tool, snapshot_particles

PROG = "layer_mixing.py"
REQUIRED = ("snapshots/count", "snapshots/time", "particles/position", "particles/id")


def layers_by_height(y, ids, n_layers):
    """Layer index 0..N-1 of each particle (equal counts, bottom first);
    ties in height go by id."""
    order = np.lexsort((ids, y))  # by y, then by id
    layer = np.empty(len(y), dtype=int)
    layer[order] = (np.arange(len(y)) * n_layers) // len(y)
    return layer


def initial_layers(f, path, n_layers):
    """Snapshot 0 of the open file f: the layer of each of its particles and
    its height, as arrays indexed by particle id (-1 and NaN for ids not
    present), and its particle count. ToolError for too few particles or
    invalid ids or heights."""
    ids0 = np.asarray(snapshot_particles(f, 0, "id"), dtype=np.int64)
    y0 = np.asarray(snapshot_particles(f, 0, "position")[:, 1], dtype=float)
    n = len(ids0)
    if n < n_layers:
        raise ToolError(f"{path}: {n} particles in snapshot 0 cannot fill {n_layers} layers")
    if ids0.min() < 0 or len(np.unique(ids0)) != n or not np.all(np.isfinite(y0)):
        raise ToolError(f"{path}: snapshot 0 holds invalid particle ids or positions")
    layer0 = np.full(ids0.max() + 1, -1, dtype=int)
    layer0[ids0] = layers_by_height(y0, ids0, n_layers)
    height0 = np.full(ids0.max() + 1, np.nan)
    height0[ids0] = y0
    return (layer0, height0), n


def snapshot_layers(initial, ids, y, n_layers, path, k):
    """For snapshot k (particle ids and heights): each particle's layer at
    t = 0 in the snapshot's order (-1 for particles that were not in
    snapshot 0), the persistence P and the number of particles it counts,
    those present both in snapshot 0 and in snapshot k. P is the fraction
    of them in the same layer at t = 0 and now, both layerings of equal
    count over those particles alone (module docstring). ToolError for
    invalid or repeated ids, non-finite heights, or fewer shared particles
    than layers."""
    layer0, height0 = initial
    if len(ids) and (ids.min() < 0 or len(np.unique(ids)) != len(ids)):
        raise ToolError(f"{path}: snapshot {k} holds invalid or repeated particle ids")
    if not np.all(np.isfinite(y)):
        raise ToolError(f"{path}: snapshot {k} holds non-finite positions")
    known = ids < len(layer0)
    known[known] = layer0[ids[known]] >= 0
    before = np.full(len(ids), -1, dtype=int)
    before[known] = layer0[ids[known]]
    shared = ids[known]
    if len(shared) < n_layers:
        raise ToolError(f"{path}: snapshot {k} shares {len(shared)} particles with snapshot 0, too few for "
                        f"{n_layers} layers")
    # with every particle of snapshot 0 present this is layer0[shared] itself
    then = layers_by_height(height0[shared], shared, n_layers)
    now = layers_by_height(y[known], shared, n_layers)
    return before, float(np.mean(now == then)), len(shared)


def mixing_index(persistence, n_layers):
    """M = (1 - P) / (1 - 1/N): 0 intact, about 1 mixed."""
    return (1.0 - persistence) / (1.0 - 1.0 / n_layers)


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("file", help="dpm output file OUT/<scene-name>.h5")
    ap.add_argument("--layers", type=int, default=6, help="number of layers (default 6, as plot_snapshot.py)")
    ap.add_argument("--time", action="append", default=None,
                    help="time in s of a snapshot (nearest is taken) or 'last'; may be repeated")
    ap.add_argument("--json", action="store_true", help="print a JSON object instead of the table")
    args = ap.parse_args(argv)
    if args.layers < 2:
        ap.error("--layers must be at least 2")

    rows = []
    with open_dpm(args.file, REQUIRED) as f:
        count = min(int(np.asarray(f["snapshots/count"]).reshape(-1)[0]), f["snapshots/time"].shape[0])
        if count <= 0:
            raise ToolError(f"{args.file}: holds no snapshot yet (snapshots/count = 0)")
        times = np.asarray(f["snapshots/time"][:count], dtype=float)
        picks = range(count) if args.time is None else [pick_snapshot(times, t, args.file) for t in args.time]
        initial, n = initial_layers(f, args.file, args.layers)
        for k in picks:
            ids = np.asarray(snapshot_particles(f, k, "id"), dtype=np.int64)
            y = np.asarray(snapshot_particles(f, k, "position")[:, 1], dtype=float)
            _, p, shared = snapshot_layers(initial, ids, y, args.layers, args.file, k)
            rows.append({"snapshot": int(k), "time_s": float(times[k]), "persistence": p,
                         "mixing": mixing_index(p, args.layers), "particles": shared})

    if args.json:
        print(json.dumps({"file": args.file, "layers": args.layers, "particles": n, "snapshots": rows}))
        return 0
    print(f"{args.file}: {n} particles in {args.layers} layers of equal count by height at t = 0 "
          f"(random heights: persistence {1.0 / args.layers:.3f} on average)")
    print(f"{'snapshot':>8}  {'t (s)':>8}  {'persistence':>11}  {'mixing':>6}  {'particles':>9}")
    for r in rows:
        print(f"{r['snapshot']:>8}  {r['time_s']:>8.4g}  {r['persistence']:>11.4f}  {r['mixing']:>6.3f}  "
              f"{r['particles']:>9}")
    return 0


if __name__ == "__main__":
    run_tool(main, PROG)
