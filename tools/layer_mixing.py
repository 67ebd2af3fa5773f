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

Without --time every snapshot is listed; --time takes the snapshots nearest
to the given times (seconds, or `last`). --json prints one JSON object
instead of the table.

Exit codes: 0 success, 2 bad input (missing file, not dpm output, time
outside the run, bad option), 1 anything unexpected.
"""
import argparse
import json

import numpy as np

from dpm_output import ToolError, open_dpm, pick_snapshot, run_tool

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
    """The layer of each particle in snapshot 0 of the open file f, as an
    array indexed by particle id (-1 for ids not present), and the particle
    count. ToolError for too few particles or invalid ids or heights."""
    ids0 = np.asarray(f["particles/id"][0], dtype=np.int64)
    y0 = np.asarray(f["particles/position"][0][:, 1], dtype=float)
    n = len(ids0)
    if n < n_layers:
        raise ToolError(f"{path}: {n} particles cannot fill {n_layers} layers")
    if ids0.min() < 0 or len(np.unique(ids0)) != n or not np.all(np.isfinite(y0)):
        raise ToolError(f"{path}: snapshot 0 holds invalid particle ids or positions")
    layer0 = np.full(ids0.max() + 1, -1, dtype=int)
    layer0[ids0] = layers_by_height(y0, ids0, n_layers)
    return layer0, n


def snapshot_layers(layer0, n, ids, y, n_layers, path, k):
    """For snapshot k (particle ids and heights): each particle's layer at
    t = 0, in the snapshot's order, and the persistence P, the fraction of
    particles still in that layer. ToolError when the snapshot holds other
    particles than snapshot 0 or non-finite heights."""
    if len(ids) != n or ids.min() < 0 or ids.max() >= len(layer0) or np.any(layer0[ids] < 0) \
            or len(np.unique(ids)) != n:
        raise ToolError(f"{path}: snapshot {k} holds other particles than snapshot 0 "
                        "(particles left or entered the domain)")
    if not np.all(np.isfinite(y)):
        raise ToolError(f"{path}: snapshot {k} holds non-finite positions")
    before = layer0[ids]
    return before, float(np.mean(layers_by_height(y, ids, n_layers) == before))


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
        layer0, n = initial_layers(f, args.file, args.layers)
        for k in picks:
            ids = np.asarray(f["particles/id"][k], dtype=np.int64)
            y = np.asarray(f["particles/position"][k][:, 1], dtype=float)
            _, p = snapshot_layers(layer0, n, ids, y, args.layers, args.file, k)
            rows.append({"snapshot": int(k), "time_s": float(times[k]), "persistence": p,
                         "mixing": mixing_index(p, args.layers)})

    if args.json:
        print(json.dumps({"file": args.file, "layers": args.layers, "particles": n, "snapshots": rows}))
        return 0
    print(f"{args.file}: {n} particles in {args.layers} layers of equal count by height at t = 0 "
          f"(random heights: persistence {1.0 / args.layers:.3f} on average)")
    print(f"{'snapshot':>8}  {'t (s)':>8}  {'persistence':>11}  {'mixing':>6}")
    for r in rows:
        print(f"{r['snapshot']:>8}  {r['time_s']:>8.4g}  {r['persistence']:>11.4f}  {r['mixing']:>6.3f}")
    return 0


if __name__ == "__main__":
    run_tool(main, PROG)
