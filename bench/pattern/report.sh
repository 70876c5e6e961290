#!/usr/bin/env bash
# Prints the pattern component's Markdown section of bench/RESULTS.md from benchmarks run now.
# Usage: bench/pattern/report.sh BUILD_DIR   (e.g. build/release). Takes about a minute.
set -euo pipefail
build=${1:?usage: report.sh BUILD_DIR}
bench=$build/bench
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bench/bench_pattern_generator" --benchmark_min_time=0.3 --benchmark_format=json >"$tmp/gen.json" 2>/dev/null
"$bench/bench_pattern_index" --benchmark_min_time=0.2 --benchmark_format=json >"$tmp/index.json" 2>/dev/null
"$bench/bench_pattern_decoder" --benchmark_min_time=0.3 --benchmark_format=json >"$tmp/dec.json" 2>/dev/null
python3 - "$tmp" <<'PY'
import json, sys, os
tmp = sys.argv[1]
def load(name):
    with open(os.path.join(tmp, name)) as f:
        return json.load(f)
gen, index, dec = load("gen.json"), load("index.json"), load("dec.json")
ctx = gen["context"]
print("### Pattern (generator, codeword indexes, decoder)\n")
print(f"Measured by `bench/pattern/report.sh` on {ctx['num_cpus']} CPUs at {ctx['mhz_per_cpu']} MHz "
      f"({ctx['date']}). CPU time is the time of the benchmark thread (the machine is shared, wall time is "
      "also given).\n")
print("#### Generation (Sec. 3.3.4) and check, seed 1\n")
print("| pattern | n | d | index | CPU ms | wall ms | tries | dead ends | ok | goal |")
print("|---|---|---|---|---|---|---|---|---|---|")
goals = {(125, 8): "≤ 10 ms", (250, 8): "≤ 100 ms"}
for b in gen["benchmarks"]:
    if not b["name"].startswith("BM_Pattern_Generate"):
        continue
    parts = dict(p.split(":") for p in b["name"].split("/")[1:])
    size, n, d = int(parts["size"]), parts["n"], int(parts["d"])
    print(f"| {size}x{size} | {n} | {d} | {b.get('label','')} | {b['cpu_time']:.1f} | {b['real_time']:.1f} | "
          f"{int(b['tries'])} | {int(b['backtracks'])} | {'yes' if b['ok'] else 'no'} | {goals.get((size, d), '')} |")
for b in gen["benchmarks"]:
    if b["name"].startswith("BM_Pattern_Check"):
        print(f"\nIndependent brute-force checker, 125x125 / 7x7 (100,259,880 pairs): {b['cpu_time']:.1f} ms CPU "
              f"({b['real_time']:.1f} ms wall).")
print("\n#### Index queries, 14,161 stored 49-bit words (125x125 / 7x7 / d=8 windows)\n")
print("Queries: half pattern windows with 0-5 flipped bits, half random words. Baseline: the text's naive "
      "per-pixel comparison against every stored word.\n")
naive = {}
for b in index["benchmarks"]:
    if "NaivePerPixel" in b["name"]:
        naive[int(b["name"].split("radius:")[1])] = b["items_per_second"]
print("| query | radius | index | m | queries/s (CPU) | × naive |")
print("|---|---|---|---|---|---|")
for b in index["benchmarks"]:
    name = b["name"]
    if "NaivePerPixel" in name:
        r = int(name.split("radius:")[1])
        print(f"| nearest | {r} | naive per-pixel | - | {b['items_per_second']:.3g} | 1.0 |")
        continue
    parts = dict(p.split(":") for p in name.split("/")[1:])
    r = int(parts["radius"])
    kind = "contains" if "Contains" in name else "nearest"
    m = parts["m"] if parts["m"] != "0" else "auto"
    if b.get("label") != "multi-index-hash":
        m = "-"
    ratio = b["items_per_second"] / naive[r] if r in naive else float("nan")
    print(f"| {kind} | {r} | {b.get('label','')} | {m} | {b['items_per_second']:.3g} | {ratio:.1f} |")
print("\n#### Decoding one 250x250 camera image (α = 0.5, t = 3), goal ≤ 2 ms\n")
print("| index | CPU ms | wall ms | decoded / windows |")
print("|---|---|---|---|")
for b in dec["benchmarks"]:
    if b["name"].startswith("BM_Pattern_Decode/"):
        print(f"| {b.get('label','')} | {b['cpu_time']:.2f} | {b['real_time']:.2f} | "
              f"{int(b['decoded'])} / {int(b['windows'])} |")
    elif "Setup" in b["name"]:
        print(f"\nDecoder set-up (index of the 14,161 pattern words, once per pattern): {b['cpu_time']:.2f} ms CPU.")
PY
