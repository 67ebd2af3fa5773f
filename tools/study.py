#!/usr/bin/python3
"""Run a parameter study: one dpm run per variant of a base scene, metrics from each run, a CSV table and figures.

    tools/study.py STUDY.toml [--jobs N] [--threads N] [--dpm PATH] [--out DIR]
                   [--retry-failed] [--rerun-changed] [--max-runs N] [--dry-run] [--no-figures]

The study file (TOML, docs/studies.md) names a base scene, the variants
(a grid of --set values, [[grid]], and/or explicit lists of --set
overrides, [[runs]]), the metrics to take from each run's output file
([[metrics]]: a probe's pressure RMS and dominant frequency, the mean
collisional dissipation rate, a series column at a time or reduced over
t >= skip, a bubble probe's diameter, a reduction of a [[statistics]]
dataset) and the figures to draw ([[figures]]), as in the sweeps of thesis
ch. 4 (the RMS of the pressure fluctuation against e, mu and the
dissipation rate, Figs 4.3-4.5).

Each variant runs `dpm run SCENE --out OUT/runs/LABEL --set ...` in its own
folder, named by its key=value pairs, which also holds run.json (the sets,
the commands, their exit codes and wall times, the status, the metrics) and
dpm.log. Runs go one at a time, or --jobs at a time. A run whose run.json
says done (exit 0, output file present) is skipped; an interrupted one
(stopped by a signal, or left behind by a study.py that was killed) is
continued with `dpm run --resume` from its checkpoint, or started again when
it has none; a failed one (exit 1, 2 or 3) is kept as failed unless
--retry-failed. SIGINT (Ctrl-C) or SIGTERM stops launching runs and passes
the signal on to the running dpm processes, which write a checkpoint and
exit; the study exits with 130 (143) and the next call resumes them.

At the end it writes OUT/<name>.csv (one row per variant: its folder, the
variant values, status, exit code, wall time, the metrics) and the figures
(PNG), and prints a short table. The metrics are read again from every
finished run's output file at each call, so metrics added to the study
file apply to runs done before.

Exit codes: 0 every run done and every metric computed; 2 bad input (the
study file, its scene, the dpm binary, an option, changed runs without
--rerun-changed); 3 a run failed or a metric could not be computed (the
CSV holds the rest); 4 runs left to do (--max-runs, or a run stopped by a
signal from elsewhere): call again to continue; 130 and 143 stopped by
SIGINT and SIGTERM; 1 anything unexpected.
"""
import argparse
import csv
import ctypes
import fcntl
import hashlib
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import tomllib

# Let a running (or killed) simulation's file be read: dpm keeps it open for
# writing, and HDF5's file locking would otherwise refuse a second opener.
os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")

import numpy as np  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from dpm_output import (ToolError, open_dpm, pressure_fluctuation, read_pressure_probe, run_tool,  # noqa: E402
                        save_figure, series_rows)
from pressure_signal import analyse, dissipation_rates  # noqa: E402

PROG = "study.py"
TOOLS = os.path.dirname(os.path.abspath(__file__))
DEFAULT_DPM = os.path.join(os.path.dirname(TOOLS), "build", "openmp", "dpm")
LOCK_WAIT_S = 60.0  # how long to wait for the runs of an earlier study.py to stop
LABEL_MAX = 100     # longest folder name built from the key=value pairs

STUDY_KEYS = {"name": str, "scene": str, "out": str, "jobs": int, "threads": int, "sets": list,
              "checkpoint_every": str}
GRID_KEYS = {"key": str, "values": list, "name": str}
RUN_KEYS = {"sets": list, "label": str}
FIGURE_KEYS = {"x": str, "y": str, "series": str, "file": str, "title": str, "xlabel": str, "ylabel": str,
               "logx": bool, "logy": bool}
COMMON_METRIC_KEYS = {"kind": str, "name": str}
METRIC_KINDS = {
    "rms": {"probe": str, "skip": float},
    "frequency": {"probe": str, "skip": float, "segment": float},
    "dissipation_rate": {"skip": float, "part": str},
    "series": {"column": str, "at": float, "skip": float, "until": float, "reduce": str},
    "bubble": {"probe": str, "at": float, "skip": float, "until": float, "reduce": str},
    "statistic": {"statistics": str, "dataset": str, "reduce": str, "component": int, "species": int},
}
SERIES_REDUCTIONS = ("mean", "min", "max", "rms", "first", "last")
STATISTIC_REDUCTIONS = ("mean", "min", "max", "sum")
PARTS = ("total", "normal", "tangential")
SIGNAL_EXIT = {signal.SIGINT: 130, signal.SIGTERM: 143}


# ---- the study file ---------------------------------------------------------

def type_name(t):
    return {str: "a string", int: "an integer", float: "a number", list: "an array", bool: "true or false"}[t]


def check_table(table, where, allowed, required=()):
    """`table` as a dict with only the keys of `allowed` (key -> type),
    numbers accepted for float keys; ToolError naming `where` otherwise."""
    if not isinstance(table, dict):
        raise ToolError(f"{where} must be a table")
    for k, v in table.items():
        if k not in allowed:
            raise ToolError(f"{where}: unknown key '{k}' (known: {', '.join(sorted(allowed))})")
        t = allowed[k]
        ok = (isinstance(v, (int, float)) and not isinstance(v, bool)) if t is float else \
            (isinstance(v, t) and not (t is int and isinstance(v, bool)))
        if not ok:
            raise ToolError(f"{where}: '{k}' must be {type_name(t)}, got {v!r}")
    for k in required:
        if k not in table:
            raise ToolError(f"{where}: the key '{k}' is required")
    return table


def key_text(k):
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k)


def set_text(v):
    """A TOML value as the text of a --set override (docs/scenes.md)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # a TOML basic string
    if isinstance(v, list):
        return "[" + ", ".join(set_text(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{key_text(k)} = {set_text(x)}" for k, x in v.items()) + "}"
    return v.isoformat()  # TOML dates and times


def shown(v):
    """A variant value as the CSV and the folder names show it."""
    return v if isinstance(v, str) else set_text(v)


def parse_set(text, where):
    """(key, value) of a "key.path=value" override; the value as TOML reads
    it, or the text itself when it is not TOML (dpm takes it as a string)."""
    if not isinstance(text, str):
        raise ToolError(f"{where}: a --set override must be a string \"key.path=value\", got {text!r}")
    key, eq, value = text.partition("=")
    if not eq or not key.strip():
        raise ToolError(f"{where}: '{text}': expected key.path=value")
    try:
        v = tomllib.loads("v = " + value)["v"]
    except tomllib.TOMLDecodeError:
        v = value
    return key.strip(), v


class Variant:
    def __init__(self, sets, values, parts):
        self.sets = sets      # the variant's own --set overrides
        self.values = values  # column -> value (CSV, figures)
        self.parts = parts    # pieces of the folder name
        self.label = None


def sanitise(text):
    return re.sub(r"[^A-Za-z0-9._=+-]", "_", text)


def digest(sets):
    return hashlib.sha1("\n".join(sets).encode()).hexdigest()[:10]


def name_variants(variants):
    """Stable, readable folder names: the sanitised key=value pairs; a
    hash of the sets is added to a name that is too long or shared."""
    for v in variants:
        label = "_".join(sanitise(p) for p in v.parts) or "base"
        if len(label) > LABEL_MAX:
            label = label[:LABEL_MAX - 11] + "-" + digest(v.sets)
        v.label = label
    seen = {}
    for v in variants:
        seen.setdefault(v.label, []).append(v)
    for label, group in seen.items():
        if len(group) > 1:
            for v in group:
                v.label = label[:LABEL_MAX - 11] + "-" + digest(v.sets)


class Study:
    pass


def metric_name(m):
    kind = m["kind"]
    if kind in ("rms", "frequency"):
        return kind + ("_" + m["probe"] if "probe" in m else "")
    if kind == "dissipation_rate":
        return kind + ("" if m.get("part", "total") == "total" else "_" + m["part"])
    if kind in ("series", "bubble"):
        column = m["column"] if kind == "series" else "d_" + m["probe"]
        if "at" in m:
            return f"{column}_at_{m['at']:g}"
        return f"{column}_{m.get('reduce', 'mean')}" + (f"_until_{m['until']:g}" if "until" in m else "")
    return f"{m['statistics']}_{m['dataset']}_{m.get('reduce', 'mean')}"


def read_study(path, args):
    if not os.path.exists(path):
        raise ToolError(f"{path}: no such file")
    try:
        with open(path, "rb") as fh:
            doc = tomllib.load(fh)
    except tomllib.TOMLDecodeError as e:
        raise ToolError(f"{path}: not a valid TOML file: {e}")
    except (OSError, UnicodeDecodeError) as e:
        raise ToolError(f"{path}: cannot read it: {e}")
    check_table(doc, path, {"study": dict, "grid": list, "runs": list, "metrics": list, "figures": list},
                required=("study",))
    s = Study()
    st = check_table(doc["study"], f"{path}: [study]", STUDY_KEYS, required=("name", "scene"))
    s.path = path
    s.name = st["name"]
    if not re.fullmatch(r"[A-Za-z0-9_.-]+", s.name) or s.name.startswith("."):
        raise ToolError(f"{path}: [study] name '{s.name}': use letters, digits, '_', '-' and '.' (it names "
                        "the CSV file)")
    here = os.path.dirname(os.path.abspath(path))
    s.scene = os.path.join(here, st["scene"])
    if not os.path.isfile(s.scene):
        raise ToolError(f"{path}: [study] scene '{st['scene']}': no such file ({s.scene})")
    with open(s.scene, "rb") as fh:
        s.scene_sha256 = hashlib.sha256(fh.read()).hexdigest()
    s.out = os.path.abspath(args.out) if args.out else os.path.join(here, st.get("out", s.name))
    s.jobs = args.jobs if args.jobs is not None else st.get("jobs", 1)
    s.threads = args.threads if args.threads is not None else st.get("threads", 1)
    if s.jobs < 1 or s.threads < 1:
        raise ToolError(f"{path}: [study] jobs and threads must be at least 1")
    s.checkpoint_every = st.get("checkpoint_every")
    s.sets = list(st.get("sets", []))
    for text in s.sets:
        parse_set(text, f"{path}: [study] sets")

    # the variants: the grid's cartesian product, each explicit run with each grid point
    axes = []
    for i, g in enumerate(doc.get("grid", [])):
        where = f"{path}: [[grid]] {i + 1}"
        check_table(g, where, GRID_KEYS, required=("key", "values"))
        parse_set(g["key"] + "=0", where)
        if not g["values"]:
            raise ToolError(f"{where}: 'values' is empty")
        axes.append((g["key"], g.get("name", g["key"]), g["values"]))
    points = [([], {}, [])]
    for key, name, values in axes:
        points = [(sets + [f"{key}={set_text(v)}"], dict(vals, **{name: v}), parts + [f"{name}={shown(v)}"])
                  for sets, vals, parts in points for v in values]
    runs = []
    for i, r in enumerate(doc.get("runs", [])):
        where = f"{path}: [[runs]] {i + 1}"
        check_table(r, where, RUN_KEYS, required=("sets",))
        pairs = [parse_set(text, where) for text in r["sets"]]
        parts = [r["label"]] if "label" in r else [f"{k}={shown(v)}" for k, v in pairs]
        runs.append((list(r["sets"]), dict(pairs), parts))
    if not runs:
        runs = [([], {}, [])]
    s.variants = [Variant(rs + gs, dict(rv, **gv), rp + gp) for rs, rv, rp in runs for gs, gv, gp in points]
    s.columns = []
    for v in s.variants:
        for c in v.values:
            if c not in s.columns:
                s.columns.append(c)
    sets_seen = {}
    for v in s.variants:
        key = tuple(v.sets)
        if key in sets_seen:
            raise ToolError(f"{path}: two variants have the same overrides: {' '.join(v.sets) or '(none)'}")
        sets_seen[key] = v
    name_variants(s.variants)

    s.metrics = []
    for i, m in enumerate(doc.get("metrics", [])):
        where = f"{path}: [[metrics]] {i + 1}"
        if not isinstance(m, dict) or "kind" not in m:
            raise ToolError(f"{where}: the key 'kind' is required (one of {', '.join(METRIC_KINDS)})")
        kind = m["kind"]
        if kind not in METRIC_KINDS:
            raise ToolError(f"{where}: unknown metric kind '{kind}' (known: {', '.join(METRIC_KINDS)})")
        check_table(m, where + f" (kind \"{kind}\")", dict(COMMON_METRIC_KEYS, **METRIC_KINDS[kind]),
                    required={"series": ("column",), "bubble": ("probe",),
                              "statistic": ("statistics", "dataset")}.get(kind, ()))
        if "skip" in m and not (math.isfinite(m["skip"]) and m["skip"] >= 0):
            raise ToolError(f"{where}: 'skip' must be a time of 0 s or more")
        if "segment" in m and not (math.isfinite(m["segment"]) and m["segment"] > 0):
            raise ToolError(f"{where}: 'segment' must be a time of more than 0 s")
        if "at" in m and ("reduce" in m or "skip" in m or "until" in m):
            raise ToolError(f"{where}: give either 'at' (the value at a time) or 'reduce' with 'skip' and 'until'")
        if "until" in m and not (math.isfinite(m["until"]) and m["until"] > m.get("skip", 0.0)):
            raise ToolError(f"{where}: 'until' must be a time after 'skip' (default 0 s)")
        if kind in ("series", "bubble") and m.get("reduce", "mean") not in SERIES_REDUCTIONS:
            raise ToolError(f"{where}: reduce '{m['reduce']}': one of {', '.join(SERIES_REDUCTIONS)}")
        if kind == "statistic" and m.get("reduce", "mean") not in STATISTIC_REDUCTIONS:
            raise ToolError(f"{where}: reduce '{m['reduce']}': one of {', '.join(STATISTIC_REDUCTIONS)}")
        if kind == "dissipation_rate" and m.get("part", "total") not in PARTS:
            raise ToolError(f"{where}: part '{m['part']}': one of {', '.join(PARTS)}")
        m = dict(m)
        m.setdefault("name", metric_name(m))
        if m["name"] in s.columns or m["name"] in [x["name"] for x in s.metrics] or \
                m["name"] in ("folder", "status", "exit_code", "wall_s"):
            raise ToolError(f"{where}: the name '{m['name']}' is taken: give the metric another 'name'")
        s.metrics.append(m)

    s.figures = []
    known = ["folder"] + s.columns + [m["name"] for m in s.metrics]
    for i, fg in enumerate(doc.get("figures", [])):
        where = f"{path}: [[figures]] {i + 1}"
        check_table(fg, where, FIGURE_KEYS, required=("x", "y"))
        for k in ("x", "y", "series"):
            if k in fg and fg[k] not in known:
                raise ToolError(f"{where}: {k} = '{fg[k]}' is neither a variant key nor a metric (known: "
                                f"{', '.join(known) or 'none'})")
        fg = dict(fg)
        fg.setdefault("file", sanitise(f"{fg['y']}_vs_{fg['x']}") + ".png")
        if os.path.basename(fg["file"]) != fg["file"] or not fg["file"].endswith(".png"):
            raise ToolError(f"{where}: file '{fg['file']}' must be a file name ending in .png (it is written to "
                            "the study's folder)")
        s.figures.append(fg)
    return s


# ---- one run ------------------------------------------------------------------

def read_json(path):
    try:
        with open(path) as fh:
            return json.load(fh)
    except (OSError, ValueError):
        return None


def write_json(path, record):
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        json.dump(record, fh, indent=1)
        fh.write("\n")
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def output_file(folder):
    """The run's output file OUT/<scene-name>.h5 (its one .h5 that is not a
    checkpoint), None when there is none."""
    try:
        names = sorted(n for n in os.listdir(folder) if n.endswith(".h5") and not n.endswith(".checkpoint.h5"))
    except OSError:
        return None
    return os.path.join(folder, names[0]) if len(names) == 1 else None


def checkpoint_of(folder):
    try:
        return any(n.endswith(".checkpoint.h5") for n in os.listdir(folder))
    except OSError:
        return False


class Run:
    def __init__(self, study, variant):
        self.v = variant
        self.label = variant.label
        self.folder = os.path.join(study.out, "runs", variant.label)
        self.json = os.path.join(self.folder, "run.json")
        self.sets = study.sets + variant.sets
        self.record = read_json(self.json)

    def status(self):
        r = self.record
        if r is None:
            return "pending"
        if r.get("status") == "done" and r.get("exit_code") == 0 and output_file(self.folder):
            return "done"
        if r.get("status") == "failed":
            return "failed"
        return "interrupted"  # running (left by a killed study.py), interrupted, or done without output

    def stale(self, study):
        r = self.record
        return r is not None and (r.get("sets") != self.sets or r.get("scene_sha256") != study.scene_sha256)


def error_message(log, offset):
    """The first line of what dpm wrote in this attempt that says error, else its last line."""
    try:
        with open(log, "rb") as fh:
            fh.seek(offset)
            lines = [x.strip() for x in fh.read().decode("utf-8", "replace").splitlines() if x.strip()]
    except OSError:
        return ""
    for x in lines:
        if "error" in x.lower():
            return x
    return lines[-1] if lines else ""


# PR_SET_PDEATHSIG: a dpm run gets SIGTERM when study.py dies (a kill -9),
# writes its checkpoint and exits 143, instead of running on unobserved
try:
    LIBC = ctypes.CDLL(None, use_errno=True)
    PRCTL = LIBC.prctl
except (OSError, AttributeError):
    PRCTL = None


def child_setup():
    if PRCTL is not None:
        PRCTL(1, int(signal.SIGTERM), 0, 0, 0)


class Runner:
    def __init__(self, study, args, dpm, lock_fd):
        self.study, self.args, self.dpm, self.lock_fd = study, args, dpm, lock_fd
        self.active = {}  # Popen -> (run, start time, log offset, resumed)
        self.stopping = None
        self.started = 0

    def on_signal(self, sig, frame):
        self.stopping = self.stopping or sig
        for p in self.active:
            try:
                os.kill(p.pid, sig)
            except ProcessLookupError:
                pass

    def command(self, run, resume):
        s = self.study
        cmd = [self.dpm, "run", s.scene]
        cmd += ["--resume", run.folder] if resume else ["--out", run.folder]
        cmd += ["--threads", str(s.threads)]
        if s.checkpoint_every is not None:
            cmd += ["--checkpoint-every", s.checkpoint_every]
        for text in run.sets:
            cmd += ["--set", text]
        return cmd

    def plan(self, run):
        """'skip', 'fresh' or 'resume'."""
        st = run.status()
        if st == "done":
            return "skip"
        if st == "failed":
            if not self.args.retry_failed:
                return "skip"
            # an I/O error (exit 1) leaves the last checkpoint to continue from;
            # exit 2 and 3 come back the same from it
            return "resume" if run.record.get("exit_code") == 1 and checkpoint_of(run.folder) else "fresh"
        if st == "interrupted" and checkpoint_of(run.folder) and output_file(run.folder):
            return "resume"
        return "fresh"

    def launch(self, run, how):
        s = self.study
        if how == "fresh":
            if os.path.isdir(run.folder):
                shutil.rmtree(run.folder)
            os.makedirs(run.folder)
            run.record = {"label": run.label, "study": s.name, "scene": s.scene, "scene_sha256": s.scene_sha256,
                          "sets": run.sets, "variant": {k: shown(v) for k, v in run.v.values.items()},
                          "wall_s": 0.0, "attempts": []}
        cmd = self.command(run, how == "resume")
        log = os.path.join(run.folder, "dpm.log")
        offset = os.path.getsize(log) if os.path.exists(log) else 0
        run.record.update(status="running", exit_code=None, message=None, command=cmd)
        write_json(run.json, run.record)
        print(f"{PROG}: {'resume' if how == 'resume' else 'start'} {run.label}", flush=True)
        with open(log, "ab") as fh:
            p = subprocess.Popen(cmd, stdout=fh, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                 start_new_session=True, preexec_fn=child_setup, pass_fds=(self.lock_fd,))
        self.active[p] = (run, time.monotonic(), offset, how == "resume")
        self.started += 1
        if self.stopping:  # a signal between the check and the launch
            os.kill(p.pid, self.stopping)

    def finish(self, p, rc):
        run, t0, offset, resumed = self.active.pop(p)
        wall = time.monotonic() - t0
        r = run.record
        r["attempts"].append({"command": r["command"], "exit_code": rc, "wall_s": wall, "resumed": resumed})
        r["wall_s"] += wall
        r["exit_code"] = rc
        log = os.path.join(run.folder, "dpm.log")
        if rc == 0 and output_file(run.folder):
            r["status"] = "done"
            r["output"] = os.path.basename(output_file(run.folder))
            r["metrics"] = metrics_of(self.study, run)[0]
            note = ""
        elif rc == 0:
            r["status"], r["message"] = "failed", "dpm exited 0 but left no output file"
            note = ": " + r["message"]
        elif rc in (130, 143) or rc < 0:
            r["status"] = "interrupted"
            by = signal.Signals(-rc).name if rc < 0 else ("SIGINT" if rc == 130 else "SIGTERM")
            r["message"] = f"stopped by {by}" + ("" if checkpoint_of(run.folder) else
                                                 "; no checkpoint: it starts again")
            note = ": " + r["message"]
        else:
            r["status"], r["message"] = "failed", error_message(log, offset)
            note = f": {r['message']}"
        write_json(run.json, r)
        print(f"{PROG}: {r['status']} {run.label} (exit {rc}, {wall:.1f} s){note}", flush=True)

    def run_all(self, runs):
        todo = [(run, self.plan(run)) for run in runs]
        todo = [(run, how) for run, how in todo if how != "skip"]
        limit = self.args.max_runs
        old = {sig: signal.signal(sig, self.on_signal) for sig in SIGNAL_EXIT}
        try:
            while True:
                while todo and len(self.active) < self.study.jobs and not self.stopping and \
                        (limit is None or self.started < limit):
                    self.launch(*todo.pop(0))
                if not self.active:
                    break
                time.sleep(0.05)
                for p in list(self.active):
                    rc = p.poll()
                    if rc is not None:
                        self.finish(p, rc)
        finally:
            for sig, h in old.items():
                signal.signal(sig, h)
        return len(todo)


# ---- metrics --------------------------------------------------------------------

def series_value(f, path, column, m):
    if "series/" + column not in f:
        cols = sorted(k for k in f["series"].keys() if k.startswith(column[:2])) if column[:2] in ("p_", "d_") \
            else []
        raise ToolError(f"{path}: no series column {column}" + (f"; it has {', '.join(cols)}" if cols else ""))
    nt = series_rows(f, path)
    t = np.asarray(f["series/time"][:nt], dtype=float)
    x = np.asarray(f["series/" + column][:nt], dtype=float)
    if "at" in m:
        at = m["at"]
        tol = 1e-9 * max(1.0, abs(t[-1])) + 1e-12
        if at < t[0] - tol or at > t[-1] + tol:
            raise ToolError(f"{path}: t = {at:g} s is outside the series (t = {t[0]:g} s to {t[-1]:g} s)")
        return float(x[int(np.argmin(np.abs(t - at)))])
    keep = t >= m.get("skip", 0.0) - 1e-12
    if "until" in m:
        keep &= t <= m["until"] + 1e-12
    if not np.any(keep):
        window = f"skip {m.get('skip', 0.0):g} s" + (f" and until {m['until']:g} s" if "until" in m else "")
        raise ToolError(f"{path}: {window} leave no row: the series runs from t = {t[0]:g} s to {t[-1]:g} s")
    x = x[keep]
    red = m.get("reduce", "mean")
    if red == "rms":
        return float(np.sqrt(np.mean((x - np.mean(x)) ** 2)))
    return float({"mean": np.mean, "min": np.min, "max": np.max, "first": lambda a: a[0],
                  "last": lambda a: a[-1]}[red](x))


def statistic_value(f, path, m):
    group = "statistics/" + m["statistics"]
    if group not in f:
        have = sorted(f["statistics"].keys()) if "statistics" in f else []
        raise ToolError(f"{path}: no statistics '{m['statistics']}'; " +
                        (f"it has {', '.join(have)}" if have else "the scene has no [[statistics]]"))
    g = f[group]
    if not float(np.asarray(g["samples"]).reshape(-1)[0]) > 0:
        raise ToolError(f"{path}: statistics '{m['statistics']}' holds no samples (the run stopped before "
                        "its start, or was written before the end of the run)")
    if m["dataset"] not in g or m["dataset"] in ("samples", "sample_times"):
        raise ToolError(f"{path}: statistics '{m['statistics']}' has no cell dataset '{m['dataset']}' (it has "
                        f"{', '.join(k for k in sorted(g.keys()) if k not in ('samples', 'sample_times'))})")
    a = np.asarray(g[m["dataset"]][()], dtype=float)
    if "species" in m:
        if not m["dataset"].startswith("species_") or not 0 <= m["species"] < a.shape[0]:
            raise ToolError(f"{path}: species {m['species']} does not index '{m['dataset']}' (shape {a.shape})")
        a = a[m["species"]]
    if "component" in m:
        if a.ndim < 3 or not 0 <= m["component"] < a.shape[-1]:
            raise ToolError(f"{path}: component {m['component']} does not index '{m['dataset']}' (shape {a.shape})")
        a = a[..., m["component"]]
    if not np.any(np.isfinite(a)):
        raise ToolError(f"{path}: statistics '{m['statistics']}' '{m['dataset']}' holds no finite value")
    return float({"mean": np.nanmean, "min": np.nanmin, "max": np.nanmax, "sum": np.nansum}[m.get("reduce", "mean")](a))


def metric_value(path, m):
    """The metric `m` of the output file `path` (None: not defined, e.g. the
    normal part of a soft-sphere run's dissipation); ToolError when it cannot
    be computed."""
    kind = m["kind"]
    skip = m.get("skip", 0.0)
    if kind == "frequency":
        return analyse(path, m.get("probe"), skip, m.get("segment"))["f_peak"]
    with open_dpm(path, ("series/count", "series/time")) as f:
        if kind == "rms":
            _, t, p = read_pressure_probe(f, path, m.get("probe"))
            try:
                return pressure_fluctuation(t, p, skip)[1]
            except ValueError:
                raise ToolError(f"{path}: skip {skip:g} s leaves no row: the series ends at t = {t[-1]:g} s")
        if kind == "dissipation_rate":
            nt = series_rows(f, path)
            t = np.asarray(f["series/time"][:nt], dtype=float)
            rows = np.flatnonzero(t >= skip - 1e-12)
            if len(rows) < 2:
                raise ToolError(f"{path}: skip {skip:g} s leaves {len(rows)} row(s): a rate needs two")
            return dissipation_rates(f, path, rows, t)[PARTS.index(m.get("part", "total"))]
        if kind == "series":
            return series_value(f, path, m["column"], m)
        if kind == "bubble":
            return series_value(f, path, "d_" + m["probe"], m)
        return statistic_value(f, path, m)


def metrics_of(study, run):
    """{name: value} of a finished run and the list of error messages."""
    values, errors = {}, []
    h5 = output_file(run.folder)
    for m in study.metrics:
        try:
            values[m["name"]] = metric_value(h5, m)
        except ToolError as e:
            values[m["name"]] = None
            errors.append(f"run {run.label}: metric {m['name']}: {e}")
    return values, errors


# ---- the table and the figures ---------------------------------------------------

def cell(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return shown(v)


def numeric(v):
    if isinstance(v, bool) or v is None:
        return None
    if isinstance(v, (int, float)):
        return float(v)
    return None


def draw_figure(study, fg, rows, out):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    xs_all = [r[fg["x"]] for r in rows if r.get(fg["x"]) is not None]
    categorical = any(numeric(x) is None for x in xs_all)
    cats = []
    for x in xs_all:
        if shown(x) not in cats:
            cats.append(shown(x))
    groups = {}
    for r in rows:
        key = shown(r[fg["series"]]) if "series" in fg and r.get(fg["series"]) is not None else None
        groups.setdefault(key, []).append(r)
    drawn = 0
    for key, rs in groups.items():
        pts = []
        for r in rs:
            x, y = r.get(fg["x"]), numeric(r.get(fg["y"]))
            if x is None or y is None or not math.isfinite(y):
                continue
            xv = float(cats.index(shown(x))) if categorical else numeric(x)
            pts.append((xv, y))
        if not pts:
            continue
        pts.sort()
        label = None if key is None else f"{fg['series']} = {key}"
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", linewidth=1.0, markersize=5, label=label)
        drawn += len(pts)
    if categorical:
        ax.set_xticks(range(len(cats)))
        ax.set_xticklabels(cats)
    if fg.get("logx"):
        ax.set_xscale("log")
    if fg.get("logy"):
        ax.set_yscale("log")
    if "series" in fg and drawn:
        ax.legend(fontsize=8)
    ax.set_xlabel(fg.get("xlabel", fg["x"]))
    ax.set_ylabel(fg.get("ylabel", fg["y"]))
    ax.set_title(fg.get("title", f"{study.name}: {fg['y']} against {fg['x']} ({drawn} runs)"), fontsize=10)
    ax.grid(True, color="0.9", linewidth=0.5)
    save_figure(fig, out, 150)
    return drawn


def print_table(header, lines):
    widths = [max(len(h), *(len(x[i]) for x in lines)) if lines else len(h) for i, h in enumerate(header)]
    for x in [header] + lines:
        print("  ".join(c.ljust(w) for c, w in zip(x, widths)).rstrip())


def report(study, runs, no_figures):
    """Writes the CSV and the figures, prints the table; returns the error
    messages of the metrics."""
    errors = []
    rows = []
    for run in runs:
        st = run.status()
        r = run.record or {}
        row = {"folder": run.label, **run.v.values, "status": st,
               "exit_code": r.get("exit_code"), "wall_s": r.get("wall_s")}
        if st == "done":
            values, errs = metrics_of(study, run)
            errors += errs
            row.update(values)
        rows.append(row)
    names = [m["name"] for m in study.metrics]
    header = ["folder"] + study.columns + ["status", "exit_code", "wall_s"] + names
    csv_path = os.path.join(study.out, study.name + ".csv")
    tmp = csv_path + ".tmp"
    with open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for row in rows:
            w.writerow([cell(row.get(h)) for h in header])
    os.replace(tmp, csv_path)
    for e in errors:
        print(f"{PROG}: {e}", file=sys.stderr)
    short = ["run", "status", "wall"] + names
    lines = [[row["folder"], row["status"], "" if row["wall_s"] is None else f"{row['wall_s']:.1f} s"] +
             ["" if row.get(n) is None else f"{row[n]:.5g}" for n in names] for row in rows]
    print_table(short, lines)
    print(f"{PROG}: wrote {csv_path}")
    if not no_figures:
        for fg in study.figures:
            out = os.path.join(study.out, fg["file"])
            n = draw_figure(study, fg, rows, out)
            print(f"{PROG}: wrote {out} ({n} points)")
    return errors


# ---- main ---------------------------------------------------------------------

def take_lock(out):
    """An exclusive lock on OUT/.study.lock, held by this process and by the
    dpm runs it starts (they inherit it), so that a second study.py on the
    same folder waits for the runs of a killed one to stop."""
    fd = os.open(os.path.join(out, ".study.lock"), os.O_RDWR | os.O_CREAT, 0o644)
    deadline = time.monotonic() + LOCK_WAIT_S
    said = False
    while True:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return fd
        except BlockingIOError:
            if time.monotonic() > deadline:
                os.close(fd)
                raise ToolError(f"{out}: another study.py (or a dpm run of one that was stopped) still uses "
                                f"this folder after {LOCK_WAIT_S:g} s of waiting")
            if not said:
                print(f"{PROG}: waiting for another study.py (or the dpm runs it left) to finish with {out}",
                      flush=True)
                said = True
            time.sleep(0.1)


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("study", help="study file (TOML, docs/studies.md)")
    ap.add_argument("--jobs", "-j", type=int, default=None, help="runs at a time (default: [study] jobs, else 1)")
    ap.add_argument("--threads", type=int, default=None, help="OpenMP threads per run (default: [study] "
                    "threads, else 1)")
    ap.add_argument("--dpm", default=None, help="the dpm binary (default: $DPM, else build/openmp/dpm of this "
                    "repository)")
    ap.add_argument("--out", default=None, help="the study's folder (default: [study] out, else a folder named "
                    "after the study next to the study file)")
    ap.add_argument("--retry-failed", action="store_true", help="run the failed runs again")
    ap.add_argument("--rerun-changed", action="store_true", help="run again the runs whose scene file or "
                    "overrides have changed since they ran (default: refuse)")
    ap.add_argument("--max-runs", type=int, default=None, help="start at most this many runs in this call")
    ap.add_argument("--dry-run", action="store_true", help="list the runs and what would be done; run nothing")
    ap.add_argument("--no-figures", action="store_true", help="draw no figures")
    args = ap.parse_args(argv)
    if args.jobs is not None and args.jobs < 1:
        ap.error("--jobs must be at least 1")
    if args.threads is not None and args.threads < 1:
        ap.error("--threads must be at least 1")
    if args.max_runs is not None and args.max_runs < 0:
        ap.error("--max-runs must be 0 or more")

    study = read_study(args.study, args)
    dpm = os.path.abspath(args.dpm or os.environ.get("DPM") or DEFAULT_DPM)
    if not (os.path.isfile(dpm) and os.access(dpm, os.X_OK)):
        raise ToolError(f"{dpm}: no dpm binary there: build it (cmake --build build/openmp --target dpm) or "
                        "give --dpm PATH (or set DPM)")
    runs = [Run(study, v) for v in study.variants]
    stale = [r for r in runs if r.stale(study)]
    if stale and not args.rerun_changed:
        raise ToolError(f"{len(stale)} run(s) ran with another scene file or other overrides than the study "
                        f"file now gives ({', '.join(r.label for r in stale[:3])}{', ...' if len(stale) > 3 else ''}"
                        f" in {os.path.join(study.out, 'runs')}): run with --rerun-changed to run them again, or "
                        "give the study another name or --out")

    if args.dry_run:
        runner = Runner(study, args, dpm, -1)
        for run in runs:
            how = "rerun (changed)" if run in stale else runner.plan(run)
            print(f"{run.label}: {run.status()}, {how}" +
                  ("" if how == "skip" else ": " + " ".join(runner.command(run, how == "resume"))))
        return 0

    os.makedirs(os.path.join(study.out, "runs"), exist_ok=True)
    lock = take_lock(study.out)
    for run in stale:
        print(f"{PROG}: {run.label}: the scene file or the overrides changed: it runs again")
        run.record = None
        shutil.rmtree(run.folder, ignore_errors=True)
    if study.jobs * study.threads > (os.cpu_count() or 1):
        print(f"{PROG}: note: {study.jobs} runs of {study.threads} thread(s) at a time on "
              f"{os.cpu_count()} cores")
    runner = Runner(study, args, dpm, lock)
    left = runner.run_all(runs)
    errors = report(study, runs, args.no_figures)
    if runner.stopping:
        print(f"{PROG}: stopped by {signal.Signals(runner.stopping).name}: call it again to resume")
        return SIGNAL_EXIT[runner.stopping]
    status = [r.status() for r in runs]
    failed = status.count("failed")
    if failed or errors:
        print(f"{PROG}: {failed} run(s) failed, {len(errors)} metric(s) could not be computed")
        return 3
    if left or "interrupted" in status or "pending" in status:
        print(f"{PROG}: {status.count('interrupted') + status.count('pending')} run(s) left to do: call it again "
              "to continue")
        return 4
    return 0


if __name__ == "__main__":
    run_tool(main, PROG)
