#!/usr/bin/env bash
# Prints the gesture component's section of bench/RESULTS.md from one run: HMM speed against GHMM
# (same binary, same models and data), recognition time of one gesture, and the accuracy goals
# (train on one synthetic teacher, test on 10 other synthetic users) over five seeds.
# Usage: bench/gesture/report.sh BUILD_DIR   (about 1 minute)
set -euo pipefail
build="${1:?usage: report.sh BUILD_DIR}"
bench="$build/bench/bench_gesture_hmm"
cli="$build/tools/onlinesurg"
[ -x "$bench" ] || { echo "no $bench (build the release preset first)" >&2; exit 1; }
[ -x "$cli" ] || { echo "no $cli (build the release preset first)" >&2; exit 1; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
load_before="$(cut -d' ' -f1 /proc/loadavg)"
"$bench" --benchmark_min_time=0.1 --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_format=json >"$tmp/bench.json" 2>"$tmp/bench.err"
for seed in 1 2 3 4 5; do
  "$cli" -q gesture eval --json --seed "$seed" >"$tmp/eval$seed.json"
done
load_after="$(cut -d' ' -f1 /proc/loadavg)"
python3 - "$tmp" "$load_before" "$load_after" "$(nproc)" <<'PY'
import json, sys, os
tmp = sys.argv[1]
data = json.load(open(os.path.join(tmp, "bench.json")))
rows = {}
for b in data["benchmarks"]:
    if b.get("aggregate_name") == "median":
        rows[b["run_name"]] = b
def us(b, key="cpu_time"):
    scale = {"ms": 1e3, "us": 1.0, "ns": 1e-3, "s": 1e6}[b["time_unit"]]
    return b[key] * scale
cases = {"0": "left-right 5 states x 24 symbols", "1": "ergodic 16 states x 32 symbols"}
print("### Gesture commands (gesture): discrete HMMs and the recogniser")
print()
print(f"One run of `bench_gesture_hmm` (median of 3 repetitions) and `onlinesurg gesture eval --seed 1..5`; "
      f"{sys.argv[4]} cores, load average {sys.argv[2]} before / {sys.argv[3]} after. The machine is shared, so "
      "the tables give CPU time of the benchmark thread (wall time in parentheses).")
print()
have_ghmm = any(k.startswith("BM_Hmm_Forward_ghmm") for k in rows)
print("#### HMM algorithms: onlinesurg vs GHMM 0.9 (same models, same sequences, same run)")
print()
if not have_ghmm:
    print("GHMM (libghmm-dev) was not found at configure time: peer columns are empty.")
    print()
print("| algorithm | model | T | onlinesurg µs | GHMM µs | speed-up | max abs. difference | same Viterbi path |")
print("|---|---|---:|---:|---:|---:|---:|---|")
for algo in ("Forward", "Viterbi", "BaumWelch"):
    for key in sorted(k for k in rows if k.startswith(f"BM_Hmm_{algo}_onlinesurg/")):
        tail = key.split("/", 1)[1]
        case = tail.split("/")[0].split(":")[1]
        t = tail.split("/")[1].split(":")[1]
        ours = rows[key]
        peer = rows.get(f"BM_Hmm_{algo}_ghmm/{tail}")
        label = {"Forward": "forward ln P", "Viterbi": "Viterbi", "BaumWelch": "Baum-Welch, 25 seq. x 10 it."}[algo]
        o = f"{us(ours):.1f} ({us(ours, 'real_time'):.1f})"
        if peer:
            p = f"{us(peer):.1f} ({us(peer, 'real_time'):.1f})"
            ratio = f"{us(peer) / us(ours):.2f}x"
            diff = f"{peer.get('diff', float('nan')):.2g}"
            path = ("yes" if peer.get("path_equal", 0) == 1 else "no") if algo == "Viterbi" else ""
        else:
            p, ratio, diff, path = "", "", "", ""
        print(f"| {label} | {cases[case]} | {t} | {o} | {p} | {ratio} | {diff} | {path} |")
print()
print("Goal: faster than the peer. Differences are of ln P (forward, Baum-Welch: total over the 25 "
      "sequences after 10 iterations, floor 0) and of the Viterbi log-probability.")
print()
print("#### Recognition of one gesture (resampling, features, quantisation, 4 HMMs + null model)")
print()
print("| gesture | samples at 10 Hz | CPU µs | wall µs | recognised correctly |")
print("|---|---:|---:|---:|---|")
for key in sorted(k for k in rows if k.startswith("BM_Gesture_Recognize/")):
    b = rows[key]
    print(f"| {b.get('label', key)} | {b.get('samples', 0):.0f} | {us(b):.1f} | {us(b, 'real_time'):.1f} | "
          f"{'yes' if b.get('correct', 0) == 1 else 'no'} |")
print()
print("Goal: ≤ 100 µs per gesture.")
print()
print("#### Accuracy: 25 demonstrations per gesture of one synthetic teacher, 10 other synthetic users x 10 per class")
print()
print("| seed | gestures correct | null class taken for a command | test demos | mean recognition ms |")
print("|---:|---:|---:|---:|---:|")
accs, nulls = [], []
for seed in range(1, 6):
    e = json.load(open(os.path.join(tmp, f"eval{seed}.json")))
    accs.append(e["gesture_accuracy"]); nulls.append(e["null_false_command_rate"])
    print(f"| {seed} | {100*e['gesture_accuracy']:.1f} % | {100*e['null_false_command_rate']:.1f} % | "
          f"{e['test_demonstrations']} | {e['recognition_ms_mean']:.3f} |")
print(f"| mean | {100*sum(accs)/len(accs):.1f} % | {100*sum(nulls)/len(nulls):.1f} % | | |")
print()
print("Goals: ≥ 95 % correct, ≤ 2 % null-class demonstrations taken for a command (the study's real users: "
      "89.6 % right actions by gesture vs 94.8 % by menu). Synthetic users only: JIGSAWS is not on this machine, "
      "so the leave-one-user-out comparison with Ahmidi et al. 2017 was not run.")
PY
