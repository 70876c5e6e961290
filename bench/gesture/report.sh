#!/usr/bin/env bash
# Prints the gesture component's section of bench/RESULTS.md from one run: HMM speed against GHMM
# (same binary, same models and data), recognition time of one gesture, the accuracy goals
# (train on one synthetic teacher, test on 10 other synthetic users) over ten seeds, and the
# JIGSAWS leave-one-user-out evaluation when the data set is present.
# Usage: bench/gesture/report.sh BUILD_DIR   (about 1-2 minutes without JIGSAWS)
# JIGSAWS: $JIGSAWS_DIR, default ../shared/data/jigsaws next to the repository, holding the task
# folders (Suturing/, Knot_Tying/, Needle_Passing/ with kinematics/AllGestures and transcriptions).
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
seeds="1 2 3 4 5 6 7 8 9 10"
dev_seeds="$(seq -s ' ' 101 140)"  # used while choosing the rejection rule: not held out
for seed in $seeds $dev_seeds; do
  "$cli" -q gesture eval --json --seed "$seed" >"$tmp/eval$seed.json"
done
here="$(cd "$(dirname "$0")/../.." && pwd)"
jigsaws="$(realpath -m "${JIGSAWS_DIR:-$here/../shared/data/jigsaws}")"
jig_tasks=""
if [ -d "$jigsaws" ]; then
  for task in Suturing Knot_Tying Needle_Passing; do
    [ -d "$jigsaws/$task" ] || continue
    if "$cli" -q gesture jigsaws "$jigsaws/$task" --task "$task" --json >"$tmp/jig_$task.json" \
      2>"$tmp/jig_$task.err"; then
      jig_tasks="$jig_tasks $task"
    else
      echo "jigsaws $task failed: $(cat "$tmp/jig_$task.err")" >"$tmp/jig_$task.failed"
      jig_tasks="$jig_tasks $task"
    fi
  done
fi
load_after="$(cut -d' ' -f1 /proc/loadavg)"
python3 - "$tmp" "$load_before" "$load_after" "$(nproc)" "$seeds" "$jigsaws" "$jig_tasks" "$dev_seeds" <<'PY'
import json, sys, os
tmp = sys.argv[1]
seeds = [int(s) for s in sys.argv[5].split()]
jigsaws_dir, jig_tasks = sys.argv[6], sys.argv[7].split()
dev_seeds = [int(s) for s in sys.argv[8].split()]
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
print(f"One run of `bench_gesture_hmm` (median of 3 repetitions) and `onlinesurg gesture eval --seed {seeds[0]}..{seeds[-1]}`; "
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
print("#### Recognition of one demonstration (resampling, features, quantisation, 4 HMMs + null model, likelihood-ratio test)")
print()
print("| demonstration | samples at 10 Hz | CPU µs | wall µs | decided correctly |")
print("|---|---:|---:|---:|---|")
for key in sorted(k for k in rows if k.startswith("BM_Gesture_Recognize/")):
    b = rows[key]
    print(f"| {b.get('label', key)} | {b.get('samples', 0):.0f} | {us(b):.1f} | {us(b, 'real_time'):.1f} | "
          f"{'yes' if b.get('correct', 0) == 1 else 'no'} |")
print()
print("Goal: ≤ 100 µs per gesture.")
print()
print("#### Accuracy: one synthetic teacher (25 demonstrations per gesture + 100 of manipulation), 10 other synthetic users x 10 per class")
print()
print("Rejection: likelihood-ratio test of the best gesture HMM against the null (manipulation) model; the threshold "
      "τ is chosen on the teacher's demonstrations only, by 5-fold cross-validation: the split-conformal bound "
      "for α = 1 % of the out-of-fold manipulation scores (with about 100 scores: the largest), at least 0. "
      "The rule's form and defaults (total instead of per-symbol ratio, 1-state null model, 100 manipulation "
      "demonstrations, α) were compared on development seeds 101-140 (summary below), not on these evaluation seeds; "
      "only a first look at the previous rule's false commands (mostly short manipulations) used seeds 1-10.")
print()
print("| seed | gestures correct | null class taken for a command | τ (nats) | teacher out-of-fold gestures accepted | test demos | mean recognition ms |")
print("|---:|---:|---:|---:|---:|---:|---:|")
accs, nulls = [], []
for seed in seeds:
    e = json.load(open(os.path.join(tmp, f"eval{seed}.json")))
    c = e["training"]["calibration"]
    accs.append(e["gesture_accuracy"]); nulls.append(e["null_false_command_rate"])
    print(f"| {seed} | {100*e['gesture_accuracy']:.1f} % | {100*e['null_false_command_rate']:.1f} % | "
          f"{c['ratio_threshold']:.2f} | {c['heldout_gestures_accepted']}/{c['heldout_gestures']} | "
          f"{e['test_demonstrations']} | {e['recognition_ms_mean']:.3f} |")
print(f"| mean | {100*sum(accs)/len(accs):.1f} % | {100*sum(nulls)/len(nulls):.1f} % | | | | |")
print(f"| worst | {100*min(accs):.1f} % | {100*max(nulls):.1f} % | | | | |")
ok_acc = sum(a >= 0.95 for a in accs); ok_null = sum(n <= 0.02 + 1e-12 for n in nulls)
print()
print(f"Goals: ≥ 95 % correct (met on {ok_acc} of {len(seeds)} seeds), ≤ 2 % null-class demonstrations taken "
      f"for a command (met on {ok_null} of {len(seeds)} seeds). The study's real users: 89.6 % right actions by "
      "gesture vs 94.8 % by menu. Synthetic users only.")
print()
dacc, dnull = [], []
for seed in dev_seeds:
    e = json.load(open(os.path.join(tmp, f"eval{seed}.json")))
    dacc.append(e["gesture_accuracy"]); dnull.append(e["null_false_command_rate"])
bad = [f"{s} ({100*n:.0f} %)" for s, n in zip(dev_seeds, dnull) if n > 0.02 + 1e-12]
print(f"Same run, the {len(dev_seeds)} development seeds {dev_seeds[0]}-{dev_seeds[-1]} (used to choose the rule's "
      f"form and defaults, so not held out): gestures correct mean {100*sum(dacc)/len(dacc):.1f} %, worst "
      f"{100*min(dacc):.1f} % (≥ 95 % on {sum(a >= 0.95 for a in dacc)} of {len(dev_seeds)} seeds); null taken for a command mean "
      f"{100*sum(dnull)/len(dnull):.2f} %, worst {100*max(dnull):.1f} % (≤ 2 % on "
      f"{sum(n <= 0.02 + 1e-12 for n in dnull)} of {len(dev_seeds)} seeds"
      + (f"; above: seeds {', '.join(bad)}" if bad else "") + ").")
print()
print("#### JIGSAWS: leave-one-user-out per-segment gesture classification")
print()
if not jig_tasks:
    print(f"Skipped: data absent (no JIGSAWS task folders under `{jigsaws_dir}`; set JIGSAWS_DIR). "
          "Literature reference, not measured here: ~80 % frame-wise accuracy for HMM-based methods "
          "(Ahmidi et al. 2017, LOUO).")
else:
    print("| task | users | segments | mean segment accuracy | mean frame-wise accuracy | pooled frame-wise | reference (Ahmidi et al. 2017, not measured here) |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    notes = []
    for task in jig_tasks:
        failed = os.path.join(tmp, f"jig_{task}.failed")
        if os.path.exists(failed):
            notes.append(open(failed).read().strip())
            continue
        j = json.load(open(os.path.join(tmp, f"jig_{task}.json")))
        segs = sum(u["segments"] for u in j["users"])
        print(f"| {task} | {len(j['users'])} | {segs} | {100*j['mean_segment_accuracy']:.1f} % | "
              f"{100*j['mean_frame_accuracy']:.1f} % | {100*j['pooled_frame_accuracy']:.1f} % | "
              f"~{100*j['reference']['frame_accuracy']:.0f} % frame-wise |")
    print()
    for n in notes:
        print(f"- {n}")
    print("Per-segment classification of the transcribed segments (boundaries given); the published ~80 % is for "
          "recognition with segmentation of the unsegmented stream, a harder task.")
PY
