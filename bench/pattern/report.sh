#!/usr/bin/env bash
# Prints the pattern component's Markdown section of bench/RESULTS.md from benchmarks run now.
# Usage: bench/pattern/report.sh BUILD_DIR   (e.g. build/release). Takes about two minutes: the
# benchmarks, then the largest d per method and size with the CLI (BUILD_DIR/tools/onlinesurg).
set -euo pipefail
build=${1:?usage: report.sh BUILD_DIR}
bench=$build/bench
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bench/bench_pattern_generator" --benchmark_min_time=0.3 --benchmark_format=json >"$tmp/gen.json" 2>/dev/null
"$bench/bench_pattern_index" --benchmark_min_time=0.2 --benchmark_format=json >"$tmp/index.json" 2>/dev/null
"$bench/bench_pattern_decoder" --benchmark_min_time=0.3 --benchmark_format=json >"$tmp/dec.json" 2>/dev/null
# Largest d: each method counts up from a start d until a run fails; the search with a time limit.
# The last success is then checked by brute force (`pattern check`) for the exact distance.
cli=$build/tools/onlinesurg
search_limit=20
: >"$tmp/largest.jsonl"
if [ -x "$cli" ]; then
  largest() {  # METHOD SIZE START_D LIMIT_S
    local method=$1 size=$2 d=$3 limit=$4 last=""
    while [ "$d" -le 49 ]; do
      local out="$tmp/run_${method}_${size}_${d}"
      if "$cli" -q pattern generate --method "$method" --size "$size" --word 7 --min-distance "$d" \
        --time-limit "$limit" --no-verify -o "$out.png" --json >"$out.result" 2>/dev/null; then
        last=$out
        d=$((d + 1))
      else
        break
      fi
    done
    local check="{}"
    if [ -n "$last" ]; then
      "$cli" -q pattern check "$last.png" --word 7 --json >"$last.check" 2>/dev/null && check=$(cat "$last.check")
    fi
    python3 - "$method" "$size" "$limit" "${last:-none}.result" "$out.result" "$check" >>"$tmp/largest.jsonl" <<'PY2'
import json, sys
method, size, limit, ok_path, fail_path, check = sys.argv[1:7]
def load(p):
    try:
        with open(p) as f:
            return json.load(f)
    except Exception:
        return None
print(json.dumps({"method": method, "size": int(size), "limit": float(limit), "ok": load(ok_path),
                  "fail": load(fail_path), "check": json.loads(check)}))
PY2
  }
  largest search 125 11 "$search_limit"
  largest search 250 10 "$search_limit"
  largest pseudo-random-array 125 8 60
  largest pseudo-random-array 250 8 60
fi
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
print("Search method (Sec. 3.3.4 / Fig. 3.15, the default):\n")
print("| pattern | n | d | index | CPU ms | wall ms | tries | dead ends | ok | goal |")
print("|---|---|---|---|---|---|---|---|---|---|")
goals = {(125, 8): 10.0, (250, 8): 100.0}
def goal_text(size, d, b):
    if (size, d) not in goals:
        return ""
    g = goals[(size, d)]
    if b.get("label") != "multi-index-hash":
        return f"≤ {g:g} ms"
    return f"≤ {g:g} ms: {'met' if b['cpu_time'] <= g else 'not met'}"
for b in gen["benchmarks"]:
    if not b["name"].startswith("BM_Pattern_Generate/"):
        continue
    parts = dict(p.split(":") for p in b["name"].split("/")[1:])
    size, n, d = int(parts["size"]), parts["n"], int(parts["d"])
    print(f"| {size}x{size} | {n} | {d} | {b.get('label','')} | {b['cpu_time']:.1f} | {b['real_time']:.1f} | "
          f"{int(b['tries'])} | {int(b['backtracks'])} | {'yes' if b['ok'] else 'no'} | {goal_text(size, d, b)} |")
print("\nSearch method (Sec. 3.3.4, the default): multi-index hash with the generator's substring count m "
      "(auto = about round(log2 windows) - 5 bits per substring: m = 6 for 125², 5 for 250²) against other m, "
      "Norouzi's rule being m = 4:\n")
print("| pattern | d | m | CPU ms | wall ms |")
print("|---|---|---|---|---|")
for b in gen["benchmarks"]:
    if b["name"].startswith("BM_Pattern_GenerateSubstrings"):
        parts = dict(p.split(":") for p in b["name"].split("/")[1:])
        m = parts["m"] if parts["m"] != "0" else "auto"
        print(f"| {parts['size']}x{parts['size']} | {parts['d']} | {m} | {b['cpu_time']:.1f} | {b['real_time']:.1f} |")
print("\nPseudo-random array method (folded m-sequence, `--method pseudo-random-array`): time to find a primitive "
      "polynomial whose 7x7 window code has minimum weight >= d and to fill the pattern; 'no' = every polynomial "
      "of the degree searched and none reaches d:\n")
print("| pattern | d | CPU ms | wall ms | codes tried | code min weight | ok |")
print("|---|---|---|---|---|---|---|")
for b in gen["benchmarks"]:
    if b["name"].startswith("BM_Pattern_GeneratePseudoRandomArray"):
        parts = dict(p.split(":") for p in b["name"].split("/")[1:])
        w = int(b["code_min_weight"])
        print(f"| {parts['size']}x{parts['size']} | {parts['d']} | {b['cpu_time']:.3f} | {b['real_time']:.3f} | "
              f"{int(b['codes'])} | {w if w >= 0 else '-'} | {'yes' if b['ok'] else 'no'} |")
for b in gen["benchmarks"]:
    if b["name"].startswith("BM_Pattern_Check"):
        print(f"\nIndependent brute-force checker, 125x125 / 7x7 (100,259,880 pairs): {b['cpu_time']:.1f} ms CPU "
              f"({b['real_time']:.1f} ms wall).")
largest = []
lp = os.path.join(tmp, "largest.jsonl")
if os.path.exists(lp):
    with open(lp) as f:
        largest = [json.loads(line) for line in f if line.strip()]
print("\n#### Largest d, 7x7 words (stretch goal: d >= 12 on 125x125 within 60 s)\n")
if not largest:
    print("Not measured: no CLI binary in the build directory.")
else:
    print("`onlinesurg pattern generate --method M --size S --word 7 --min-distance d --time-limit L --no-verify`, d counted "
          "up until a run fails; the last success checked by brute force with `onlinesurg pattern check` "
          "(exact minimum distance over all window pairs). Times are wall clock of the generator on the shared machine.\n")
    print("| method | pattern | largest d reached | its time s | exact min distance (check) | next d | result of next d |")
    print("|---|---|---|---|---|---|---|")
    for r in largest:
        ok, fail, check = r["ok"], r["fail"], r["check"]
        size = f"{r['size']}x{r['size']}"
        reached = ok["min_distance"] if ok else "-"
        t = f"{ok['seconds']:.4f}" if ok else "-"
        exact = check.get("min_distance", "-") if check else "-"
        if check and not check.get("unique", True):
            exact = "NOT UNIQUE"
        if fail:
            nxt = fail["min_distance"]
            if fail["status"] == "time_limit":
                res = f"time limit {r['limit']:.0f} s: {fail['placed']} of {fail['windows']} windows placed"
            elif fail["status"] == "no_code":
                res = f"no code: all {fail['tries']} polynomial/torus pairs searched in {fail['seconds']:.2f} s"
            else:
                res = f"{fail['status']} after {fail['seconds']:.1f} s"
        else:
            nxt, res = "-", "-"
        print(f"| {r['method']} | {size} | {reached} | {t} | {exact} | {nxt} | {res} |")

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
print("| index | CPU ms | wall ms | decoded / windows | goal |")
print("|---|---|---|---|---|")
for b in dec["benchmarks"]:
    if b["name"].startswith("BM_Pattern_Decode/"):
        label = b.get('label', '')
        goal = ("met" if b["cpu_time"] <= 2.0 else "not met") if label.startswith("multi-index-hash") else ""
        if "rotation" in b:
            goal = f"found {b['rotation']:.1f}°" if "search" in label and "no rotation" not in label else ""
        print(f"| {label} | {b['cpu_time']:.2f} | {b['real_time']:.2f} | "
              f"{int(b['decoded'])} / {int(b['windows'])} | {goal} |")
    elif "Setup" in b["name"]:
        print(f"\nDecoder set-up (index of the 14,161 pattern words, once per pattern): {b['cpu_time']:.2f} ms CPU.")
PY
