#!/usr/bin/env python3
"""Formats Google Benchmark JSON (stdin) as a Markdown table; optional ratio rows.

usage: bench_json_to_md.py [--ratio NAME_A NAME_B LABEL]...
A ratio row divides the CPU time of benchmark NAME_B by that of NAME_A (how many times faster A is).
"""
import json
import sys


def main():
    data = json.load(sys.stdin)
    rows = [b for b in data["benchmarks"] if b.get("run_type", "iteration") == "iteration"]
    counters = []
    skip = {"name", "run_name", "run_type", "repetitions", "repetition_index", "threads", "iterations",
            "real_time", "cpu_time", "time_unit", "family_index", "per_family_instance_index",
            "aggregate_name", "aggregate_unit", "error_occurred", "error_message"}
    for b in rows:
        for k in b:
            if k not in skip and k not in counters:
                counters.append(k)
    print("| benchmark | time | CPU | " + " | ".join(counters) + " |")
    print("|---|---:|---:|" + "---:|" * len(counters))
    for b in rows:
        unit = b["time_unit"]
        cells = [f"{b['real_time']:.4g} {unit}", f"{b['cpu_time']:.4g} {unit}"]
        for k in counters:
            v = b.get(k)
            cells.append("" if v is None else f"{v:.4g}")
        print(f"| {b['name']} | " + " | ".join(cells) + " |")
    args = sys.argv[1:]
    by_name = {b["name"]: b for b in rows}
    ratios = []
    while len(args) >= 4 and args[0] == "--ratio":
        ratios.append((args[1], args[2], args[3]))
        args = args[4:]
    if ratios:
        print()
        for a, b, label in ratios:
            if a in by_name and b in by_name:
                print(f"- {label}: **{by_name[b]['cpu_time'] / by_name[a]['cpu_time']:.2f}×** "
                      f"(CPU time of {b} / {a}, same run)")


if __name__ == "__main__":
    main()
