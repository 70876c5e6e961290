"""gesture: discrete HMMs against GHMM and the recogniser (bench_gesture_hmm), the accuracy of
`onlinesurg gesture eval` over seeds, and JIGSAWS leave-one-user-out when the data set is present
($JIGSAWS_DIR, default ../shared/data/jigsaws next to the repository)."""
import os
from pathlib import Path

from . import common

TITLE = "gesture"
FLAGS = ["--benchmark_min_time=0.1", "--benchmark_repetitions=3", "--benchmark_report_aggregates_only=true"]
SEEDS = list(range(1, 11))
DEV_SEEDS = list(range(101, 141))  # used while choosing the rejection rule: not held out
JIGSAWS_TASKS = ("Suturing", "Knot_Tying", "Needle_Passing")
ALGORITHMS = (("Forward", "forward ln P"), ("Viterbi", "Viterbi"), ("BaumWelch", "Baum-Welch, 25 seq. x 10 it."))


def _jigsaws(cli, root):
    tasks = {}
    for task in JIGSAWS_TASKS:
        if not os.path.isdir(os.path.join(root, task)):
            continue
        result = common.run_json([cli, "-q", "gesture", "jigsaws", os.path.join(root, task), "--task", task, "--json"],
                                 check=False)
        tasks[task] = result if result is not None else {"failed": f"jigsaws {task} failed"}
    return tasks


def measure(build):
    load_before = common.load_average()[0]
    bench = common.run_benchmark(f"{build}/bench/bench_gesture_hmm", *FLAGS)
    spotting = common.run_benchmark(f"{build}/bench/bench_gesture_spotting", *FLAGS)
    cli = f"{build}/tools/onlinesurg"
    evals = {str(s): common.run_json([cli, "-q", "gesture", "eval", "--json", "--seed", str(s)])
             for s in SEEDS + DEV_SEEDS}
    repo = Path(__file__).resolve().parents[2]
    root = os.path.realpath(os.environ.get("JIGSAWS_DIR", str(repo.parent / "shared" / "data" / "jigsaws")))
    jigsaws = _jigsaws(cli, root) if os.path.isdir(root) else {}
    return {"hmm": bench, "spotting": spotting, "eval": evals, "jigsaws_dir": root, "jigsaws": jigsaws, "load_before": load_before,
            "load_after": common.load_average()[0], "cores": common.cores()}


def _us(b, key="cpu_time"):
    return common.time_in(b, "us", key)


def _hmm_section(runs, g):
    have_ghmm = bool(runs.family("BM_Hmm_Forward_ghmm"))
    out = ["#### HMM algorithms: onlinesurg vs GHMM 0.9 (same models, same sequences, same run)", ""]
    if not have_ghmm:
        out += ["GHMM (libghmm-dev) was not found at configure time: peer columns are empty.", ""]
    rows, speedups = [], []
    goal = g["hmm_speedup_vs_ghmm"]
    for algo, text in ALGORITHMS:
        ours_runs = sorted(runs.family(f"BM_Hmm_{algo}_onlinesurg/"), key=lambda b: b["run_name"])
        for ours in ours_runs:
            peer = runs.get(ours["run_name"].replace("_onlinesurg/", "_ghmm/", 1))
            model = f"{ours['label']} {common.counter(ours, 'states')} states x {common.counter(ours, 'symbols')} symbols"
            cells = ["", "", "", ""]
            if peer:
                speedup = _us(peer) / _us(ours)
                speedups.append(speedup)
                cells = [f"{_us(peer):.1f} ({_us(peer, 'real_time'):.1f})", f"{speedup:.2f}x",
                         f"{peer.get('diff', float('nan')):.2g}",
                         ("yes" if peer.get("path_equal", 0) == 1 else "no") if algo == "Viterbi" else ""]
            rows.append([text, model, common.counter(ours, "T"), f"{_us(ours):.1f} ({_us(ours, 'real_time'):.1f})", *cells])
    out += common.table(["algorithm", "model", "T", "onlinesurg µs", "GHMM µs", "speed-up", "max abs. difference",
                         "same Viterbi path"], rows, ["---", "---", "---:", "---:", "---:", "---:", "---:", "---"])
    out.append("")
    verdict = (f": {sum(goal.met(s) for s in speedups)} of {len(speedups)} rows {goal.bound()} "
               f"(slowest speed-up {min(speedups):.2f}x)") if speedups else ": no peer measured"
    out += [f"Goal: faster than the peer{verdict}. Differences are of ln P (forward, Baum-Welch: total over the 25 "
            "sequences after 10 iterations, floor 0) and of the Viterbi log-probability.", ""]
    return out


def _recognition_section(runs, g):
    goal = g["recognition_time"]
    out = ["#### Recognition of one demonstration (resampling, features, quantisation, 4 HMMs + null model, "
           "likelihood-ratio test)", ""]
    recognize = sorted(runs.family("BM_Gesture_Recognize/"), key=lambda b: b["run_name"])
    out += common.table(["demonstration", "samples at 10 Hz", "CPU µs", "wall µs", "decided correctly"],
                        [[b.get("label", b["run_name"]), f"{b.get('samples', 0):.0f}", f"{_us(b):.1f}",
                          f"{_us(b, 'real_time'):.1f}", "yes" if b.get("correct", 0) == 1 else "no"]
                         for b in recognize], ["---", "---:", "---:", "---:", "---"])
    worst = max((_us(b) for b in recognize), default=float("nan"))
    out += ["", f"Goal: {goal.bound()} per gesture: slowest {worst:.1f} µs CPU ({goal.verdict(worst)}).", ""]
    return out


def _accuracy_section(data, g):
    acc_goal, null_goal = g["gesture_accuracy"], g["null_false_command_rate"]
    out = ["#### Accuracy: one synthetic teacher (25 demonstrations per gesture + 100 of manipulation), 10 other "
           "synthetic users x 10 per class", "",
           "Rejection: likelihood-ratio test of the best gesture HMM against the null (manipulation) model; the "
           "threshold τ is chosen on the teacher's demonstrations only, by 5-fold cross-validation: the split-conformal "
           "bound for α = 1 % of the out-of-fold manipulation scores (with about 100 scores: the largest), at least 0. "
           "The rule's form and defaults (total instead of per-symbol ratio, 1-state null model, 100 manipulation "
           f"demonstrations, α) were compared on development seeds {DEV_SEEDS[0]}-{DEV_SEEDS[-1]} (summary below), "
           "not on these evaluation seeds; only a first look at the previous rule's false commands (mostly short "
           f"manipulations) used seeds {SEEDS[0]}-{SEEDS[-1]}.", ""]
    rows, accs, nulls = [], [], []
    for seed in SEEDS:
        e = data["eval"][str(seed)]
        c = e["training"]["calibration"]
        accs.append(e["gesture_accuracy"])
        nulls.append(e["null_false_command_rate"])
        rows.append([seed, f"{100*e['gesture_accuracy']:.1f} %", f"{100*e['null_false_command_rate']:.1f} %",
                     f"{c['ratio_threshold']:.2f}", f"{c['heldout_gestures_accepted']}/{c['heldout_gestures']}",
                     e["test_demonstrations"], f"{e['recognition_ms_mean']:.3f}"])
    rows.append(["mean", f"{100*sum(accs)/len(accs):.1f} %", f"{100*sum(nulls)/len(nulls):.1f} %", "", "", "", ""])
    rows.append(["worst", f"{100*min(accs):.1f} %", f"{100*max(nulls):.1f} %", "", "", "", ""])
    out += common.table(["seed", "gestures correct", "null class taken for a command", "τ (nats)",
                         "teacher out-of-fold gestures accepted", "test demos", "mean recognition ms"], rows,
                        ["---:"] * 7)
    ok_acc = sum(acc_goal.met(round(100 * a, 9)) for a in accs)
    ok_null = sum(null_goal.met(round(100 * n, 9)) for n in nulls)
    out += ["", f"Goals: {acc_goal.bound()} correct (met on {ok_acc} of {len(SEEDS)} seeds), {null_goal.bound()} "
            f"null-class demonstrations taken for a command (met on {ok_null} of {len(SEEDS)} seeds). Synthetic users "
            "only; for comparison, the study's real users (dissertation): 89.6 % right actions by gesture vs 94.8 % by "
            "menu.", ""]
    dacc = [data["eval"][str(s)]["gesture_accuracy"] for s in DEV_SEEDS]
    dnull = [data["eval"][str(s)]["null_false_command_rate"] for s in DEV_SEEDS]
    bad = [f"{s} ({100*n:.0f} %)" for s, n in zip(DEV_SEEDS, dnull) if not null_goal.met(round(100 * n, 9))]
    out += [f"Same run, the {len(DEV_SEEDS)} development seeds {DEV_SEEDS[0]}-{DEV_SEEDS[-1]} (used to choose the "
            f"rule's form and defaults, so not held out): gestures correct mean {100*sum(dacc)/len(dacc):.1f} %, worst "
            f"{100*min(dacc):.1f} % ({acc_goal.bound()} on {sum(acc_goal.met(round(100 * a, 9)) for a in dacc)} of "
            f"{len(DEV_SEEDS)} seeds); null taken for a command mean {100*sum(dnull)/len(dnull):.2f} %, worst "
            f"{100*max(dnull):.1f} % ({null_goal.bound()} on {len(DEV_SEEDS) - len(bad)} of {len(DEV_SEEDS)} seeds"
            + (f"; above: seeds {', '.join(bad)}" if bad else "") + ").", ""]
    return out


def _spotting_section(data, g):
    out = ["#### Spotting commands in a continuous stream (synthetic surgeons, issue 18)", ""]
    if "spotting" not in data:
        return out + ["Not measured in this run.", ""]
    b = common.Runs(data["spotting"], aggregate="median").get("BM_Gesture_SpotStream")
    if not b:
        return out + ["bench_gesture_spotting gave no result.", ""]
    c = lambda k: float(b[k])  # noqa: E731
    per_line_us = 1e6 * float(c("per_line"))
    det, false, delay, cost = (g["spotting_detection_rate"], g["spotting_false_per_hour"], g["spotting_delay"],
                               g["spotting_cost_per_line"])
    rate = 100 * c("study_detection_rate")
    rows = [["commands detected within 0.5 s of their end", f"{rate:.1f} % "
             f"({c('study_detected'):.0f}/{c('study_commands'):.0f})", det.bound(), det.verdict(round(rate, 9))],
            ["false commands per hour of manipulation", f"{c('study_false_per_hour'):.2f} ({c('study_false_alarms'):.0f} "
             f"in {c('study_manipulation_h'):.2f} h)", false.bound(), false.verdict(c("study_false_per_hour"))],
            ["detection delay, mean / max", f"{c('study_mean_delay_s'):.2f} / {c('study_max_delay_s'):.2f} s",
             delay.bound(), delay.verdict(c("study_max_delay_s"))],
            ["cost per 30 Hz line (features + token passing), CPU", f"{per_line_us:.2f} µs "
             f"({c('flat_states'):.0f} network states)", cost.bound(), cost.verdict(per_line_us)]]
    out += common.table(["measure", "value", "goal", "verdict"], rows, ["---", "---:", "---:", "---"])
    return out + ["", "Training: 4 synthetic surgeons (8 isolated demonstrations of each of the commands G7-G9, "
                  "20 manipulation cycles each for the 12-state null model); test: 3 other surgeons, ~20 min "
                  "of manipulation each with a command every 2-4 cycles, processed one line at a time with a "
                  "normaliser fitted on an unlabelled calibration recording of that surgeon.", ""]


def _jigsaws_section(data, g):
    out = ["#### JIGSAWS: leave-one-user-out gesture recognition, given segments and unsegmented stream", ""]
    if not data["jigsaws"]:
        return out + [f"Skipped: data absent (no JIGSAWS task folders under `{data['jigsaws_dir']}`; set JIGSAWS_DIR). "
                      "Literature reference, not measured here: ~80 % frame-wise accuracy for HMM-based methods "
                      "(Ahmidi et al. 2017, LOUO)."]
    rows, notes = [], []
    for task, j in data["jigsaws"].items():
        if "failed" in j:
            notes.append(f"- {j['failed']}")
            continue
        unseg = j.get("mean_unsegmented_frame_accuracy")
        rows.append([task, j.get("method", "path"), len(j["users"]), sum(u["segments"] for u in j["users"]),
                     f"{100*j['mean_segment_accuracy']:.1f} %", f"{100*j['mean_frame_accuracy']:.1f} %",
                     f"{100*min(u['frame_accuracy'] for u in j['users']):.1f} %",
                     "-" if unseg is None else f"{100*unseg:.1f} %", f"{j.get('seconds', 0):.0f} s",
                     f"~{100*j['reference']['frame_accuracy']:.0f} % frame-wise"])
        per_user = " ".join(f"{u['user']} {100*u['frame_accuracy']:.1f}/"
                            + ("-" if u.get("unsegmented_frame_accuracy") is None
                               else f"{100*u['unsegmented_frame_accuracy']:.1f}") for u in j["users"])
        notes.append(f"- {task} per user, given/unsegmented frame-wise %: {per_user}")
    out += common.table(["task", "method", "users", "segments", "mean segment accuracy (given)",
                         "mean frame-wise (given)", "worst user (given)", "mean frame-wise (unsegmented)", "time",
                         "reference (Ahmidi et al. 2017, not measured here)"], rows,
                        ["---", "---"] + ["---:"] * 8)
    out += ["", f"Goals (issue 18): given segments {g['jigsaws_given_frame_accuracy'].bound()} mean frame-wise, "
            f"worst user {g['jigsaws_worst_user'].bound()}; unsegmented {g['jigsaws_unsegmented_frame_accuracy'].bound()}; "
            f"all folds {g['jigsaws_time'].bound()}."]
    return out + [""] + notes + ["Given: the transcribed segments classified (boundaries given); unsegmented: each "
                                 "trial decoded by the gesture network (method kinematic only). The published ~80 % "
                                 "is for the unsegmented setting."]


def render(data, goals):
    g = goals["gesture"]
    runs = common.Runs(data["hmm"], aggregate="median")
    out = ["### Gesture commands (gesture): discrete HMMs and the recogniser", "",
           f"One run of `bench_gesture_hmm` (median of 3 repetitions) and `onlinesurg gesture eval --seed "
           f"{SEEDS[0]}..{SEEDS[-1]}`; {data['cores']} cores, load average {data['load_before']} before / "
           f"{data['load_after']} after. The machine is shared, so the tables give CPU time of the benchmark thread "
           "(wall time in parentheses).", ""]
    return (out + _hmm_section(runs, g) + _recognition_section(runs, g) + _accuracy_section(data, g)
            + _spotting_section(data, g) + _jigsaws_section(data, g))
