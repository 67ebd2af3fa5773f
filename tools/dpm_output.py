"""Reading dpm output for the plot tools: user-facing errors, attribute
decoding, opening and checking an output file, choosing a snapshot by
time, reading a snapshot's particles (only its own count of them),
reading a pressure probe's series and the RMS of its fluctuation, writing
a figure.
Imported by the scripts in tools/ (their own directory is on the import
path)."""
import os
import sys

# a running (or killed) simulation's file is still open for writing
os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")

import numpy as np  # noqa: E402

import h5py  # noqa: E402


class ToolError(Exception):
    """A user-facing error: printed without a traceback, exit code 2."""


def decode(value):
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.ndarray) and value.shape == ():
        return decode(value[()])
    return str(value)


def open_dpm(path, required, check=None):
    """Opens `path` read-only and checks that it is dpm output holding the
    datasets `required`; `check(f, path)`, when given, runs before that
    (it closes f and raises ToolError to refuse the file)."""
    if not os.path.exists(path):
        raise ToolError(f"{path}: no such file")
    if os.path.isdir(path):
        raise ToolError(f"{path}: is a directory, not a dpm output file (OUT/<scene-name>.h5)")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise ToolError(f"{path}: not a dpm output file (cannot open it as HDF5: {e})")
    fmt = decode(f.attrs["format"]) if "format" in f.attrs else None
    if fmt is None or not fmt.startswith("dpm-"):
        f.close()
        raise ToolError(f"{path}: not a dpm output file (no 'format' attribute \"dpm-N\" on the root group)")
    if check is not None:
        check(f, path)
    missing = [d for d in required if d not in f]
    if missing:
        f.close()
        raise ToolError(f"{path}: dpm output ({fmt}) without {', '.join(missing)}; "
                        "was it written by a different dpm version?")
    return f


def pick_snapshot(times, want, path):
    """Index of the snapshot nearest to `want` ('last' or seconds)."""
    if want == "last":
        return len(times) - 1
    try:
        t = float(want)
    except ValueError:
        raise ToolError(f"--time must be a time in seconds or 'last', got '{want}'")
    if not np.isfinite(t):
        raise ToolError(f"--time must be a finite time in seconds, got '{want}'")
    lo, hi = float(times[0]), float(times[-1])
    tol = 1e-9 * max(1.0, abs(hi)) + 1e-12
    if t < lo - tol or t > hi + tol:
        raise ToolError(f"{path}: time {t:g} s is outside the run: its {len(times)} snapshot(s) cover "
                        f"t = {lo:g} s to {hi:g} s")
    return int(np.argmin(np.abs(times - t)))


def particle_count(f, k):
    """The number of particles in snapshot k of the open dpm output file f:
    `/snapshots/particle_count[k]` (docs/output.md, "Particle counts"). The
    `/particles/*` datasets have room for N particles (the capacity), and
    the rows of record k after its particles hold fill values. Files
    written before that dataset existed filled every record: there the
    count is N. ToolError for a count outside [0, N]."""
    if "particles/position" in f:
        extent = int(f["particles/position"].shape[1])
    else:
        extent = int(np.asarray(f.attrs.get("particle_count", 0)).reshape(-1)[0])
    if "snapshots/particle_count" not in f:
        return extent
    n = int(f["snapshots/particle_count"][k])
    if not 0 <= n <= extent:
        raise ToolError(f"{f.filename}: snapshot {k} holds {n} particles by snapshots/particle_count, "
                        f"not between 0 and the particle capacity {extent} (a damaged file?)")
    return n


def snapshot_particles(f, k, name):
    """Snapshot k of the dataset `/particles/<name>` (position, velocity,
    angular_velocity, radius, species or id) as a numpy array of its
    particle_count(f, k) rows only, without the fill rows after them."""
    return np.asarray(f["particles/" + name][k, :particle_count(f, k)])


def series_rows(f, path):
    """The number of valid time-series rows (`/series/count`, bounded by the
    datasets' capacity; docs/output.md, "Fixed capacity and the two
    counts"); ToolError when there is none."""
    nt = int(np.asarray(f["series/count"]).reshape(-1)[0])
    nt = min(nt, f["series/time"].shape[0])
    if nt <= 0:
        raise ToolError(f"{path}: holds no time-series row yet (series/count = 0)")
    return nt


def read_pressure_probe(f, path, probe):
    """(name, t, p) of the pressure probe `probe` (series column p_NAME,
    docs/output.md "Probe columns") over the valid rows; `probe` None picks
    the run's only pressure probe. f must hold series/count and series/time."""
    probes = sorted(k[2:] for k in f["series"].keys() if k.startswith("p_"))
    if probe is None:
        if len(probes) != 1:
            raise ToolError(f"{path}: " + (f"holds {len(probes)} pressure probes ({', '.join(probes)}): "
                                           "choose one with --probe" if probes else
                                           "holds no pressure probe (series column p_<name>): the scene "
                                           "has no [[probes]] kind = \"pressure\""))
        probe = probes[0]
    column = "series/p_" + probe
    if column not in f:
        raise ToolError(f"{path}: no series column p_{probe}; "
                        + (f"its pressure probes are: {', '.join(probes)}" if probes
                           else "the run has no pressure probe ([[probes]] kind = \"pressure\")"))
    nt = series_rows(f, path)
    t = np.asarray(f["series/time"][:nt], dtype=float)
    p = np.asarray(f[column][:nt], dtype=float)
    return probe, t, p


def pressure_fluctuation(t, p, skip):
    """(mean, RMS of p - mean, mask of the rows) over the rows with
    t >= skip: RMS = sqrt(mean((p - mean p)^2)), the RMS of the pressure
    fluctuation of thesis ch. 4 §3 (Figs 4.3-4.5), which leaves out the
    first ~2 s of start-up. ValueError when no row is left."""
    keep = t >= skip - 1e-12
    if not np.any(keep):
        raise ValueError
    mean = float(np.mean(p[keep]))
    return mean, float(np.sqrt(np.mean((p[keep] - mean) ** 2))), keep


def statistics_entries(f, kind):
    """The names of the [[statistics]] entries of `kind` ("eulerian", "frame",
    "particle", "segregation", "tracking") in the open dpm output file f, in file order
    (docs/output.md, "Statistics"); none without /statistics."""
    if "statistics" not in f:
        return []
    return [n for n in f["statistics"].keys()
            if decode(f["statistics/" + n].attrs.get("kind", b"eulerian")) == kind]


def save_figure(fig, out, dpi, tight=True):
    """Writes `fig` to `out` (the format from its suffix) and closes it;
    ToolError when the file cannot be written. `tight`: trimmed to the
    drawn area (bbox_inches="tight"); False keeps the figure's own size,
    for figures laid out with tight_layout."""
    import matplotlib.pyplot as plt  # the caller has chosen the backend
    try:
        if tight:
            fig.savefig(out, dpi=dpi, bbox_inches="tight")
        else:
            fig.savefig(out, dpi=dpi)
    except (OSError, ValueError) as e:
        plt.close(fig)
        raise ToolError(f"cannot write {out}: {e}")
    plt.close(fig)


def run_tool(main, prog):
    """Runs a tool's main() and exits with its code; a ToolError is printed
    as "PROG: error: ..." without a traceback and exits with 2."""
    try:
        sys.exit(main())
    except ToolError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        sys.exit(2)
