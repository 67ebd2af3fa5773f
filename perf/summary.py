"""The run summary of `dpm run` as numbers, for the perf/ scripts:
    python3 perf/summary.py LOG  ->  JSON {"simulated_s", "wall_s", "stages_s"}
`wall_s` and the stages are those of the process that wrote LOG (a resumed
run: of the resumed part, which the summary says)."""
import json
import re
import sys


def read_summary(text):
    m = re.search(r"t = ([0-9.e+-]+) s in ([0-9.e+-]+) s", text)
    if m:
        sim, wall = float(m.group(1)), float(m.group(2))
    else:
        m = re.search(r"t = ([0-9.e+-]+) s in ([0-9]+) min ([0-9.]+) s", text)
        if m:
            sim, wall = float(m.group(1)), 60 * float(m.group(2)) + float(m.group(3))
        else:
            m = re.search(r"t = ([0-9.e+-]+) s in ([0-9]+) h ([0-9]+) min", text)
            sim, wall = float(m.group(1)), 3600 * float(m.group(2)) + 60 * float(m.group(3))
    stages = {k: float(v) for k, v in
              re.findall(r"(\w+) ([0-9.e+-]+) s \(\d+ calls\)", text.split("stages:")[1].split("\n")[0])}
    start = re.search(r"resumed from the checkpoint at t = ([0-9.e+-]+) s", text)
    return {"simulated_s": sim - (float(start.group(1)) if start else 0.0), "wall_s": wall, "stages_s": stages}


if __name__ == "__main__":
    print(json.dumps(read_summary(open(sys.argv[1]).read())))
