#!/usr/bin/python3
"""Draw and report the segregation of a mixture (thesis ch. 6, Figs 6.2-6.12;
cases/segregation_*.toml).

    tools/plot_segregation.py OUT.h5 [--stats NAME] [--slice H] [--time T]
                              [--frame NAME] [-o fig.png] [--dpi DPI]

Panels: the snapshot nearest --time (default the last), coloured by
species; every species' mass fraction over horizontal slices of the full
width, time-averaged from the in-run statistics entry --stats (an eulerian
entry of one column, `cells = [1, ny]`; default: the first such entry) and
from the snapshot alone (a single frame, Figs 6.3, 6.5-6.6); the
probability distribution of a species' mass fraction in a region from the
`kind = "frame"` entry --frame of one region (default: the first; Fig 6.7); the degree of
segregation over time from every series column s_<name> (docs/scenes.md,
[[statistics]] kind = "segregation").

The single frame's slices are those of --stats, or of height --slice (m)
without such an entry. Mass fractions: a slice's mass of the species over
the mass of all particles in it. From a snapshot they are exact. From the
statistics they are the species' solids fractions (species_solids_fraction)
weighted by each species' mass per solids measure (2-D: mass per disc
area, 4/3 rho R; 3-D: rho), taken from the particles of the first snapshot:
exact for species of one diameter, the species' mean for a size
distribution.

Prints: the time-averaged slices (heights of their centres and each
species' mass fraction), the single frame's, each frame entry's mean and
standard deviation with its histogram as a probability density (a frame
entry with `cells = [1, ny]`: its mean and standard deviation per slice,
the spread of the profile over the frames, Figs 6.6 and 6.9, drawn as
error bars), and per
segregation column its mean and standard deviation over the entry's
samples (from the output file's /statistics/<name>) and its value in the
last row.

Exit codes: 0 success, 2 bad input (missing file, not dpm output, a scene of
one species, no such statistics entry, bad option).
"""
import argparse
import os

from dpm_output import ToolError, decode, open_dpm, pick_snapshot, run_tool, save_figure, series_rows, \
    snapshot_particles, statistics_entries

import numpy as np  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from draw_particles import draw_particles  # noqa: E402

PROG = "plot_segregation.py"
# one colour per species, in the order of /species/name (thesis Fig 6.2:
# the densest or biggest first)
SPECIES_COLOURS = ("#b2182b", "#2166ac", "#f2b701", "#1b7837", "#762a83", "#8c510a")


def pick_entry(f, path, kind, name, accept=lambda g: True, what=""):
    """The statistics entry `name` of `kind` (None: the first that `accept`s),
    or None when the run has none and no name was asked for."""
    names = [n for n in statistics_entries(f, kind) if accept(f["statistics/" + n])]
    if name is None:
        return names[0] if names else None
    if name not in names:
        raise ToolError(f"{path}: no {kind} statistics entry '{name}'{what} (has: "
                        f"{', '.join(names) if names else 'none'})")
    return name


def samples(g):
    return int(np.asarray(g["samples"]).reshape(-1)[0])


def slice_fractions(y, mass, species, S, edges):
    """Per species, its mass over the mass of all particles in each slice
    [edges[j], edges[j+1]) (the top edge belongs to the last slice); NaN in
    an empty slice."""
    ny = len(edges) - 1
    j = np.clip(np.searchsorted(edges, y, side="right") - 1, 0, ny - 1)
    inside = (y >= edges[0]) & (y <= edges[-1])
    per = np.zeros((S, ny))
    np.add.at(per, (species[inside], j[inside]), mass[inside])
    total = per.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 0, per / np.where(total > 0, total, 1.0), np.nan)


def read_run(path, stats_name, frame_name, slice_height):
    need = ("series/count", "series/time", "snapshots/count", "species/name", "species/density",
            "particles/position", "particles/radius", "particles/species")
    with open_dpm(path, need) as f:
        names = [decode(n) for n in f["species/name"][:]]
        if len(names) < 2:
            raise ToolError(f"{path}: holds one species ({names[0] if names else 'none'}): nothing can segregate")
        run = {"scene": decode(f.attrs["scene_name"]) if "scene_name" in f.attrs else os.path.basename(path),
               "species": names, "density": np.asarray(f["species/density"][:], dtype=float),
               "dim": int(f.attrs["dimension"]), "width": float(f.attrs["domain"][0]),
               "height": float(f.attrs["domain"][1]),
               "snap_times": np.asarray(f["snapshots/time"][:int(f["snapshots/count"][0])], dtype=float)}
        if len(run["snap_times"]) == 0:
            raise ToolError(f"{path}: holds no snapshot yet")
        rows = series_rows(f, path)
        run["time"] = np.asarray(f["series/time"][:rows], dtype=float)
        run["index"] = {}
        for n in statistics_entries(f, "segregation"):
            col = "series/s_" + n
            if col in f:
                g = f["statistics/" + n]
                run["index"][n] = {"s": np.asarray(f[col][:rows], dtype=float), "samples": samples(g),
                                   "mean": float(np.asarray(g["mean_index"]).reshape(-1)[0]),
                                   "std": float(np.asarray(g["index_std"]).reshape(-1)[0]),
                                   "jetsam": decode(g.attrs["jetsam"]), "flotsam": decode(g.attrs["flotsam"]),
                                   "times": np.asarray(g["sample_times"], dtype=float)}
        # each species' mass per solids measure, from the first snapshot
        r0 = snapshot_particles(f, 0, "radius").astype(float)
        s0 = snapshot_particles(f, 0, "species").astype(int)
        rho = run["density"][s0]
        mass = rho * 4.0 / 3.0 * np.pi * r0 ** 3
        measure = np.pi * r0 ** 2 if run["dim"] == 2 else 4.0 / 3.0 * np.pi * r0 ** 3
        S = len(names)
        per_measure = np.full(S, np.nan)
        for s in range(S):
            sel = s0 == s
            if np.any(sel):
                per_measure[s] = mass[sel].sum() / measure[sel].sum()
        run["per_measure"] = per_measure
        one_column = lambda g: np.asarray(g["solids_fraction"]).shape[1] == 1  # noqa: E731
        name = pick_entry(f, path, "eulerian", stats_name, one_column, " of one column (cells = [1, ny])")
        run["stats"] = None
        if name is not None:
            g = f["statistics/" + name]
            region = np.asarray(g.attrs["region"], dtype=float)
            phi = np.asarray(g["species_solids_fraction"], dtype=float)[:, :, 0]  # [S, ny]
            run["stats"] = {"name": name, "samples": samples(g), "region": region,
                            "times": np.asarray(g["sample_times"], dtype=float), "phi": phi}
        single = lambda g: np.asarray(g["mean_fraction"]).shape == (1,)  # noqa: E731
        name = pick_entry(f, path, "frame", frame_name, single, " of one region (no cells)")
        run["frame"] = None
        if name is not None:
            g = f["statistics/" + name]
            run["frame"] = {"name": name, "species": decode(g.attrs["species"]), "samples": samples(g),
                            "region": np.asarray(g.attrs["region"], dtype=float),
                            "hist": np.asarray(g["histogram"], dtype=float),
                            "edges": np.asarray(g["bin_edges"], dtype=float),
                            "empty": int(np.asarray(g["empty_frames"]).reshape(-1)[0]),
                            "mean": float(np.asarray(g["mean_fraction"]).reshape(-1)[0]),
                            "std": float(np.asarray(g["fraction_std"]).reshape(-1)[0])}
        # frame entries over slices (cells = [1, ny]): the spread of a profile
        run["spread"] = []
        for n in statistics_entries(f, "frame"):
            g = f["statistics/" + n]
            m = np.asarray(g["mean_fraction"], dtype=float)
            if m.ndim == 2 and m.shape[1] == 1 and samples(g) > 0:
                reg = np.asarray(g.attrs["region"], dtype=float)
                ny = m.shape[0]
                run["spread"].append({"name": n, "species": decode(g.attrs["species"]), "samples": samples(g),
                                      "centres": reg[2] + (np.arange(ny) + 0.5) * (reg[3] - reg[2]) / ny,
                                      "mean": m[:, 0], "std": np.asarray(g["fraction_std"], dtype=float)[:, 0]})
    st = run["stats"]
    if st is not None:
        y0, y1 = st["region"][2], st["region"][3]
        run["edges"] = np.linspace(y0, y1, st["phi"].shape[1] + 1)
    else:
        if slice_height is None:
            raise ToolError(f"{path}: has no eulerian statistics entry of one column (cells = [1, ny]) for the "
                            "time-averaged slices; give --slice H for the single frame's slices")
        n = max(1, int(round(run["height"] / slice_height)))
        run["edges"] = np.linspace(0.0, n * slice_height, n + 1)
    return run


def snapshot(path, k):
    with open_dpm(path, ("particles/position", "particles/radius", "particles/species")) as f:
        return (snapshot_particles(f, k, "position").astype(float), snapshot_particles(f, k, "radius").astype(float),
                snapshot_particles(f, k, "species").astype(int))


def fmt(values):
    return " ".join(f"{v:.4g}" for v in values)


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("file", help="dpm output file OUT/<scene-name>.h5 of a mixture's run")
    ap.add_argument("--stats", default=None,
                    help="the eulerian [[statistics]] entry of the slices (cells = [1, ny]; default: the first)")
    ap.add_argument("--slice", type=float, default=None,
                    help="slice height for the single frame, m, when the run has no such entry")
    ap.add_argument("--time", default="last", help="the snapshot drawn: a time in s or 'last' (default)")
    ap.add_argument("--frame", default=None, help="the kind = \"frame\" entry of the PDF (default: the first)")
    ap.add_argument("-o", "--output", default=None, help="PNG to write (default: <file stem>_segregation.png)")
    ap.add_argument("--dpi", type=int, default=120, help="resolution of the PNG (default 120)")
    args = ap.parse_args(argv)
    if args.dpi < 10:
        ap.error("--dpi must be at least 10")
    if args.slice is not None and not args.slice > 0:
        ap.error("--slice must be positive")

    run = read_run(args.file, args.stats, args.frame, args.slice)
    names, S = run["species"], len(run["species"])
    edges = run["edges"]
    centres = 0.5 * (edges[:-1] + edges[1:])
    print(f"{run['scene']}: t = {run['time'][0]:g} to {run['time'][-1]:g} s; {S} species: {', '.join(names)}")
    print(f"  slice centres (m): {fmt(centres)}")
    st = run["stats"]
    averaged = None
    if st is not None and st["samples"] > 0:
        w = st["phi"] * run["per_measure"][:, None]
        total = w.sum(axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            averaged = np.where(total > 0, w / np.where(total > 0, total, 1.0), np.nan)
        print(f"  time-averaged (statistics '{st['name']}', {st['samples']} samples, t = {st['times'][0]:g} to "
              f"{st['times'][1]:g} s):")
        for s in range(S):
            print(f"    mass fraction {names[s]}: {fmt(averaged[s])}")
    elif st is not None:
        print(f"  statistics '{st['name']}': no sample yet")

    k = pick_snapshot(run["snap_times"], args.time, args.file)
    pos, rad, spc = snapshot(args.file, k)
    mass = run["density"][spc] * 4.0 / 3.0 * np.pi * rad ** 3
    single = slice_fractions(pos[:, 1], mass, spc, S, edges)
    print(f"  single frame (snapshot {k}, t = {run['snap_times'][k]:g} s):")
    for s in range(S):
        print(f"    mass fraction {names[s]}: {fmt(single[s])}")
    fr = run["frame"]
    if fr is not None:
        framed = fr["samples"] - fr["empty"]
        widths = np.diff(fr["edges"])
        pdf = fr["hist"] / (framed * widths) if framed > 0 else np.full(len(widths), np.nan)
        reg = fr["region"]
        print(f"  frame '{fr['name']}' ({fr['species']} in x = {reg[0]:g}-{reg[1]:g}, y = {reg[2]:g}-{reg[3]:g} m, "
              f"{framed} samples, {fr['empty']} empty): mean {fr['mean']:.4g}, std {fr['std']:.4g}")
        print(f"    probability density over [{fr['edges'][0]:g}, {fr['edges'][-1]:g}]: {fmt(pdf)}")
    for sp in run["spread"]:
        print(f"  over frames '{sp['name']}' ({sp['species']}, {sp['samples']} samples), slice centres (m): "
              f"{fmt(sp['centres'])}")
        print(f"    mean mass fraction: {fmt(sp['mean'])}")
        print(f"    standard deviation: {fmt(sp['std'])}")
    for n, ix in run["index"].items():
        print(f"  segregation '{n}' ({ix['jetsam']} against {ix['flotsam']}): mean {ix['mean']:.4g}, std "
              f"{ix['std']:.4g} over {ix['samples']} samples (t = {ix['times'][0]:g} to {ix['times'][1]:g} s); "
              f"last row {ix['s'][-1]:.4g}")

    panels = 2 + (fr is not None) + (len(run["index"]) > 0)
    fig = plt.figure(figsize=(4.0 + 3.6 * (panels - 1), 6))
    grid = fig.add_gridspec(1, panels, width_ratios=[1.2] + [1.6] * (panels - 1))
    W, H = run["width"], run["height"]
    palette = np.array([matplotlib.colors.to_rgba(SPECIES_COLOURS[s % len(SPECIES_COLOURS)]) for s in range(S)])
    ax = fig.add_subplot(grid[0, 0])
    draw_particles(ax, pos, rad, palette[spc], run["dim"], W, H, 300.0 / H, 0.2, 0.8)
    ax.set_title(f"t = {run['snap_times'][k]:g} s (Fig 6.2)", fontsize=9)
    ax.set_xticks([0, W])
    ax = fig.add_subplot(grid[0, 1])
    for s in range(S):
        c = SPECIES_COLOURS[s % len(SPECIES_COLOURS)]
        if averaged is not None:
            ax.plot(averaged[s], centres, "-o", color=c, markersize=3, label=f"{names[s]}, time mean")
        ax.plot(single[s], centres, "--", color=c, linewidth=1.0, label=f"{names[s]}, t = {run['snap_times'][k]:g} s")
    for sp in run["spread"]:
        s = names.index(sp["species"]) if sp["species"] in names else 0
        ax.errorbar(sp["mean"], sp["centres"], xerr=sp["std"], fmt="none", ecolor=SPECIES_COLOURS[s % 6],
                    elinewidth=0.8, capsize=2, label=f"{sp['species']}, ± std over frames")
    ax.set_xlim(0, 1)
    ax.set_xlabel("mass fraction")
    ax.set_ylabel("height (m)")
    ax.legend(fontsize=7)
    ax.set_title("slices (Figs 6.3, 6.5-6.6)", fontsize=10)
    p = 2
    if fr is not None:
        ax = fig.add_subplot(grid[0, p])
        p += 1
        ax.stairs(pdf, fr["edges"], color="k")
        ax.axvline(fr["mean"], color="tab:red", linestyle="--", linewidth=1.0, label=f"mean {fr['mean']:.3g}")
        ax.set_xlabel(f"mass fraction {fr['species']}")
        ax.set_ylabel("probability density")
        ax.legend(fontsize=8)
        ax.set_title(f"at y = {0.5 * (fr['region'][2] + fr['region'][3]):g} m (Fig 6.7)", fontsize=10)
    if run["index"]:
        ax = fig.add_subplot(grid[0, p])
        for n, ix in run["index"].items():
            ax.plot(run["time"], ix["s"], linewidth=1.0, label=f"{ix['jetsam']} / {ix['flotsam']}")
        ax.axhline(0.0, color="k", linewidth=0.5)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("degree of segregation s")
        ax.legend(fontsize=8)
        ax.set_title("segregation over time", fontsize=10)
    fig.suptitle(run["scene"], fontsize=11)
    fig.tight_layout()
    out = args.output or os.path.splitext(args.file)[0] + "_segregation.png"
    save_figure(fig, out, args.dpi, tight=False)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    run_tool(main, PROG)
