"""Shared pieces of the bench reports: running a benchmark binary for its JSON, looking runs up,
time units, Markdown tables, goals from bench/goals.json and the verdicts computed from them."""
import json
import math
import os
import re
import subprocess
from pathlib import Path

GOALS_FILE = Path(__file__).resolve().parent.parent / "goals.json"

_SCALE_TO_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}


def run_json(command, check=True):
    """Runs a command (list of str) and returns its standard output parsed as JSON.

    Standard error is discarded, as the old report scripts did (benchmarks print their context
    there). With check=False a failed command returns None instead of raising."""
    done = subprocess.run([str(c) for c in command], stdout=subprocess.PIPE,
                          stderr=subprocess.DEVNULL, text=True, check=False)
    if done.returncode != 0:
        if check:
            raise RuntimeError(f"{' '.join(map(str, command))} failed with status {done.returncode}")
        return None
    return json.loads(done.stdout)


def run_benchmark(binary, *args, check=True):
    """Google Benchmark JSON of one run of a benchmark binary with extra flags."""
    return run_json([binary, *args, "--benchmark_format=json"], check=check)


def load_average():
    """The 1, 5 and 15 minute load averages as the text of /proc/loadavg shows them."""
    try:
        with open("/proc/loadavg") as f:
            return f.read().split()[:3]
    except OSError:
        return ["?", "?", "?"]


def cores():
    return os.cpu_count() or 1


class Runs:
    """The runs of one Google Benchmark JSON document.

    aggregate: None keeps the plain iteration runs; "median" (or "mean") keeps that aggregate of
    repeated runs, keyed by run_name as the benchmark names them."""

    def __init__(self, data, aggregate=None, skip_errors=False):
        self.context = (data or {}).get("context", {})
        self.all = list((data or {}).get("benchmarks", []))
        rows = []
        for b in self.all:
            if aggregate is None:
                if b.get("run_type", "iteration") != "iteration":
                    continue
            elif b.get("aggregate_name") != aggregate:
                continue
            if skip_errors and b.get("error_occurred"):
                continue
            rows.append(b)
        self.rows = rows
        key = "name" if aggregate is None else "run_name"
        self.by_name = {b[key]: b for b in rows}

    def __getitem__(self, name):
        return self.by_name[name]

    def get(self, name):
        return self.by_name.get(name)

    def family(self, prefix):
        """Runs whose name starts with prefix, in the order the benchmark ran them."""
        return [b for b in self.rows if b.get("run_name", b["name"]).startswith(prefix)]

    def errors(self):
        return [b for b in self.all if b.get("error_occurred")]


def time_in(b, unit, key="real_time"):
    """A run's real_time or cpu_time converted to unit (ns, us, ms or s)."""
    return b[key] * _SCALE_TO_NS[b["time_unit"]] / _SCALE_TO_NS[unit]


def counter(b, name):
    """An integer-valued counter (Google Benchmark stores every counter as a double)."""
    return int(round(b[name]))


def table(header, rows, align=None):
    """Markdown table lines; align is the separator row's cells (default '---' for each)."""
    align = align or ["---"] * len(header)
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(align) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


class Goal:
    """One goal of bench/goals.json: a bound, its unit and the comparison a measurement must pass."""

    _OPS = {"<=": lambda v, g: v <= g, "<": lambda v, g: v < g,
            ">=": lambda v, g: v >= g, ">": lambda v, g: v > g}
    _SIGNS = {"<=": "≤", "<": "<", ">=": "≥", ">": ">"}

    def __init__(self, name, spec):
        self.name = name
        self.spec = spec
        self.value = spec["goal"]
        self.unit = spec.get("unit", "")
        self.comparison = spec["comparison"]
        self.description = spec.get("description", "")
        if self.comparison not in self._OPS:
            raise ValueError(f"goal {name}: comparison {self.comparison!r} is not one of {list(self._OPS)}")

    def met(self, value):
        """Whether a measured value passes the goal (NaN never does)."""
        return not (isinstance(value, float) and math.isnan(value)) and self._OPS[self.comparison](value, self.value)

    def verdict(self, value):
        return met_text(self.met(value))

    def bound(self):
        """The goal as text, e.g. '≤ 2 µs' or '≥ 2×'."""
        unit = self.unit
        sep = "" if unit in ("×", "°", "") else " "
        value = re.sub(r"e([-+])0*(\d)", r"e\1\2", f"{self.value:g}").replace("e+", "e")
        return f"{self._SIGNS[self.comparison]} {value}{sep}{unit}".rstrip()


def met_text(ok):
    return "met" if ok else "not met"


def load_goals(path=GOALS_FILE):
    """{component: {goal name: Goal}} from the goals file."""
    with open(path) as f:
        data = json.load(f)
    return {component: {name: Goal(name, spec) for name, spec in goals.items()}
            for component, goals in data.items() if not component.startswith("_")}
