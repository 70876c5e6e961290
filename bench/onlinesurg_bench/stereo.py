"""stereo: speed and memory of census + GCP MRF at 250x250x64 against OpenCV StereoSGBM / StereoBM
(bench_stereo_stereo), batch-mode memory of the CLI, Middlebury accuracy (bench_stereo_middlebury,
skipped without the data), Fig. 3.20 on a synthetic warp (bench_stereo_gcp_experiment) and on the
simulator (`onlinesurg experiment gcp|optimizers --json`)."""
import os
import shutil
import subprocess
import tempfile

from . import common

TITLE = "stereo"
MIDDLEBURY_NAMES = {"BM_Stereo_Middlebury_Ours/bp": "ours census+BP",
                    "BM_Stereo_Middlebury_Ours/gc": "ours census+alpha-expansion",
                    "BM_Stereo_Middlebury_SGBM": "OpenCV StereoSGBM HH (block 3)",
                    "BM_Stereo_Middlebury_BM": "OpenCV StereoBM (block 9)"}
BATCH_PAIRS = (2, 10)


def _timed(command, out_file, fmt):
    """Runs command under /usr/bin/time -f fmt; returns the fields time wrote."""
    subprocess.run(["/usr/bin/time", "-f", fmt, "-o", out_file, *command], stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL, check=False)
    with open(out_file) as f:
        return f.read().split()


def _batch(cli, tmp):
    """Peak RSS of the CLI alone (`stereo --help`) and of `stereo --pairs` on 2 and 10 copies of a pair."""
    subprocess.run([cli, "simulate", "--scene", "tissue", "--distance", "8", "-o", f"{tmp}/sim", "-q"],
                   stdout=subprocess.DEVNULL, check=True)
    rows = [[0, *_timed([cli, "stereo", "--help"], f"{tmp}/time0", "%M")[:1], "-", "-"]]
    for n in BATCH_PAIRS:
        os.makedirs(f"{tmp}/pairs{n}")
        for i in range(1, n + 1):
            for side in ("left", "right"):
                shutil.copy(f"{tmp}/sim/{side}.png", f"{tmp}/pairs{n}/p{i}_{side}.png")
        fields = _timed([cli, "stereo", "--pairs", f"{tmp}/pairs{n}", "-o", f"{tmp}/out{n}", "--jobs", "1", "-q"],
                        f"{tmp}/time{n}", "%M %e %U")
        rows.append([n, *fields])
    return rows


def measure(build):
    bench = f"{build}/bench"
    cli = f"{build}/tools/onlinesurg"
    load_before = " ".join(common.load_average())
    data = {"mem": common.run_benchmark(f"{bench}/bench_stereo_stereo", "--benchmark_filter=^BM_Stereo_CensusBP/",
                                        "--benchmark_min_time=0.3"),
            "speed": common.run_benchmark(f"{bench}/bench_stereo_stereo", "--benchmark_min_time=0.3"),
            "batch": []}
    if os.access(cli, os.X_OK) and os.access("/usr/bin/time", os.X_OK):
        with tempfile.TemporaryDirectory() as tmp:
            data["batch"] = _batch(cli, tmp)
    data["middlebury"] = common.run_benchmark(f"{bench}/bench_stereo_middlebury", check=False) or {"benchmarks": []}
    data["gcp"] = common.run_benchmark(f"{bench}/bench_stereo_gcp_experiment")
    data["load_before"], data["load_after"] = load_before, " ".join(common.load_average())
    if os.access(cli, os.X_OK):
        data["experiment_gcp"] = common.run_json([cli, "experiment", "gcp", "--json", "-q"])
        data["experiment_optimizers"] = common.run_json([cli, "experiment", "optimizers", "--json", "-q"])
    return data


def goal_relative(goal):
    """The part of the reference a goal allows on top of its bound (batch memory: 5 % of 2 pairs)."""
    return goal.spec.get("relative", 0.0)


def _ms(b, key):
    return common.time_in(b, "ms", key)


def _speed_rows(speed):
    """Successful runs keyed by family name (BP kernels by family/kernel label)."""
    rows = {}
    for b in speed["benchmarks"]:
        if b.get("error_occurred") or b["name"].startswith("BM_Stereo_Scale_"):
            continue
        family = b["name"].split("/")[0]
        rows[family + ("/" + b["label"] if family == "BM_Stereo_BPKernel" else "")] = b
    return rows


def _speed_section(data):
    rows = _speed_rows(data["speed"])
    peer = rows.get("BM_Stereo_OpenCVSGBM_HH")
    table_rows = []
    for name, b in rows.items():
        if name.startswith("BM_Stereo_BPKernel"):
            continue
        cpu, wall = _ms(b, "cpu_time"), _ms(b, "real_time")
        table_rows.append([name, b.get("label", ""), f"{cpu:.1f}", f"{wall:.1f}", f"{1000 / cpu:.1f}",
                           f"{cpu / _ms(peer, 'cpu_time'):.2f}" if peer else "-"])
    out = common.table(["benchmark (250x250, 64 labels)", "kernel", "CPU ms/frame", "wall ms/frame", "fps (CPU)",
                        "CPU time / StereoSGBM HH"], table_rows)
    out += ["", "BP alone (same problem, 4 levels x 8 iterations), each kernel (their labels are compared with the "
            "reference kernel's by the test BeliefPropagation.FastKernelsMatchReferenceExactly, not by this run):", ""]
    ref = rows.get("BM_Stereo_BPKernel/reference")
    kernels = [[b["label"], f"{_ms(b, 'cpu_time'):.1f}",
                f"{_ms(ref, 'cpu_time') / _ms(b, 'cpu_time'):.1f}x" if ref else "-"]
               for name, b in rows.items() if name.startswith("BM_Stereo_BPKernel")]
    kernels += [[b["name"].split("/")[-1], f"skipped: {b.get('error_message', '')}", ""]
                for b in data["speed"]["benchmarks"] if b["name"].startswith("BM_Stereo_BPKernel") and b.get("error_occurred")]
    out += common.table(["kernel", "CPU ms", "speed-up vs reference"], kernels) + [""]
    # Endoscope scale (issue 16): the whole pipeline, both views + refinement, one StereoWorkspace kept across
    # frames (a video loop), next to StereoSGBM HH / 3-way on the same pair; CPU = the whole process, all threads.
    scale = [b for b in data["speed"]["benchmarks"] if b["name"].startswith("BM_Stereo_Scale_")]
    if scale:
        out += ["Endoscope scale, whole pipeline (both views, LR check, speckles, gap fill; one StereoWorkspace kept "
                "across frames, as a video loop) vs OpenCV StereoSGBM on the same pair; CPU and user/system are the "
                "whole process's (all threads) per frame; peak RSS is the process's peak so far (cases run in "
                "increasing size). Issue 16 goals at 640x480x128: <= 50 ms CPU on one core, <= 30 ms wall on two, "
                "<= 120 MB, system <= 5 % of user. Pipeline = the defaults (label-pruned BP from 96 labels on, "
                "pruned_bp.hpp), PipelineFullBP = the full-label path.", ""]
        rows = []
        for b in scale:
            parts = dict(p.split(":", 1) for p in b["name"].split("/")[1:] if ":" in p)
            size = f"{parts.get('w', '?')}x{parts.get('h', '?')}x{parts.get('L', '?')}"
            method = b["name"].split("/")[0].replace("BM_Stereo_Scale_", "")
            pipeline = method.startswith("Pipeline")
            if pipeline and b.get("label"):  # which BP path ran: "pruned" (labels pruned) or "full"
                method += f" ({b['label']})"
            if b.get("error_occurred"):
                rows.append([method, size, parts.get("threads", "?"), f"skipped: {b.get('error_message', '')}",
                             "", "", "", ""])
                continue
            rows.append([method, size, parts.get("threads", "?"), f"{_ms(b, 'cpu_time'):.1f}",
                         f"{_ms(b, 'real_time'):.1f}", f"{b.get('sys_pct', 0):.1f}",
                         f"{b.get('peak_MB', 0):.0f}" if pipeline else "-", f"{b.get('fps', 0):.2f}"])
        out += common.table(["method", "size", "threads", "CPU ms/frame", "wall ms/frame", "system % of user",
                             "peak RSS MB", "fps (wall)"], rows) + [""]
    return out


def _goal_lines(data, g):
    rows = _speed_rows(data["speed"])
    peer, cbp, gc = rows.get("BM_Stereo_OpenCVSGBM_HH"), rows.get("BM_Stereo_CensusBP"), rows.get("BM_Stereo_CensusExpansion")
    peak = [b for b in data["mem"]["benchmarks"] if "peak_MB" in b]
    out = []
    if cbp and peer:
        cpu, goal = _ms(cbp, "cpu_time"), g["census_bp_cpu"]
        out.append(f"- Goal ≥ 40 frames/s on one core for census + BP ({goal.bound()} CPU per frame): {cpu:.1f} ms = "
                   f"{1000 / cpu:.1f} fps ({goal.verdict(cpu)}); {cpu / _ms(peer, 'cpu_time'):.2f}x the CPU time of "
                   f"OpenCV StereoSGBM HH ({_ms(peer, 'cpu_time'):.1f} ms) in the same run.")
    if peak:
        mb, goal = peak[0]["peak_MB"], g["peak_memory"]
        out.append(f"- Goal peak memory {goal.bound()} for a 250x250x64 problem: {mb:.1f} MB peak RSS of a process "
                   f"that only runs census + BP on it (the whole process: binary, libraries, images) ({goal.verdict(mb)}).")
    if gc:
        s, goal = _ms(gc, "cpu_time") / 1000, g["alpha_expansion"]
        out.append(f"- Goal alpha-expansion {goal.bound()} on the same problem: {s:.2f} s CPU ({goal.verdict(s)}).")
    if len(data["batch"]) == 3:
        (_, m0, _, _), (n1, m1, _, u1), (n2, m2, _, u2) = data["batch"]
        m0, m1, m2 = int(m0) / 1024, int(m1) / 1024, int(m2) / 1024
        goal = g["batch_memory_growth"]
        excess = m2 - m1 * (1 + goal_relative(goal))
        out.append(f"- Batch mode (`onlinesurg stereo --pairs DIR --jobs 1`, full pipeline per pair, both views + "
                   f"refinement + PFM/PNG output; the CLI alone, `stereo --help`, peaks at {m0:.1f} MB with all "
                   f"libraries loaded): peak RSS {m1:.1f} MB for {n1} pairs ({u1} s CPU), {m2:.1f} MB for {n2} pairs "
                   f"({u2} s CPU): {(m2 - m1):+.1f} MB (goal: at most {100 * goal_relative(goal):g} % + "
                   f"{goal.value:g} MB more for {n2} pairs than for {n1}: {goal.verdict(excess)}).")
    return out + [""]


def _accuracy_section(data):
    out = []
    mb = data["middlebury"]["benchmarks"]
    if mb:
        out += ["Middlebury, bad pixels > 1 px over all pixels with known GT (invalid = bad; peers' holes filled with "
                "our fill_gaps), one parameter set for both scenes:", ""]
        rows = []
        for b in mb:
            if b.get("error_occurred"):
                rows.append([b["name"], f"skipped: {b.get('error_message', '')}", "", "", ""])
                continue
            parts = b["name"].split("/")
            key = "/".join(parts[:-2]) if b["name"].startswith("BM_Stereo_Middlebury_Ours") else parts[0]
            rows.append([MIDDLEBURY_NAMES.get(key, key), b.get("label", ""), f"{b['bad_percent']:.2f}",
                         f"{b['rms_px']:.2f}", f"{_ms(b, 'cpu_time'):.0f}"])
        out += common.table(["method", "scene", "bad > 1 px %", "RMS px", "CPU ms"], rows)
    out += ["", "Fig. 3.20 with a synthetic warp (bench_stereo_gcp_experiment): slanted plane with a binary pattern, "
            "noise sigma = 0.16, single-scale BP, GCPs from ground truth in 12 clustered patches, speckle removal only:",
            ""]
    out += common.table(["setting", "GCPs", "bad > 1 px %", "RMS px", "CPU ms"],
                        [[b["label"], f"{b['gcps']:.0f}", f"{b['bad_percent']:.2f}", f"{b['rms_px']:.2f}",
                          f"{_ms(b, 'cpu_time'):.0f}"] for b in data["gcp"]["benchmarks"]])
    return out


def _experiments(data):
    g, o = data.get("experiment_gcp"), data.get("experiment_optimizers")
    if g is None or o is None:
        return []
    out = ["", f"Fig. 3.20 on the simulator (`onlinesurg experiment gcp --json`): {g['scene']} plane ({g['tilt_deg']:g}°) "
           f"at {g['distance_mm']:g} mm, noise σ = {g['noise_sigma']}, the default pattern, **{g['gcps']['count']} GCPs "
           "decoded** in both images (pattern::decode_all_phases, row check); evaluated where the truth is known and "
           "visible in the rectified right image:", ""]
    out += common.table(["setting", "bad > 1 px %", "RMS px", "energy", "s"],
                        [[r["name"], f"{r['bad_percent']:.2f}", f"{r['rms_px']:.3f}", f"{r['energy']:.0f}",
                          f"{r['seconds']:.3f}"] for r in g["runs"]])
    runs = {r["name"]: r for r in g["runs"]}
    out += ["", f"- The text's claim, GCPs after 4 iterations beat smoothness alone after 8: "
            f"{'reproduced' if g['gcp_after_4_beats_smoothness_after_8'] else 'not reproduced'} "
            f"({runs['ad_4it_gcp']['bad_percent']:.2f} % vs {runs['ad_8it_smoothness_only']['bad_percent']:.2f} %).", "",
            f"BP vs α-expansion on the same energy (`onlinesurg experiment optimizers --json`): {o['scene']} at "
            f"{o['distance_mm']:g} mm, noise {o['noise_sigma']}, census, {o['gcps']} decoded GCPs where used; the energy "
            "is that of each optimiser's labels, accuracy after the default refinement (the simulated NanEye tissue "
            "scene with and without GCPs):", ""]
    return out + common.table(["run", "energy", "bad > 1 px %", "RMS px", "s (wall, both views)"],
                              [[r["name"], f"{r['energy']:.0f}", f"{r['bad_percent']:.2f}", f"{r['rms_px']:.3f}",
                                f"{r['seconds']:.3f}"] for r in o["runs"]])


def render(data, goals):
    g = goals["stereo"]
    ctx = data["speed"].get("context", {})
    out = ["### stereo (census + GCP MRF, BP and graph cuts)", "",
           f"Host: {ctx.get('num_cpus')} CPUs @ {ctx.get('mhz_per_cpu')} MHz, load average {data['load_before']} "
           f"before / {data['load_after']} after; one thread everywhere (OpenCV setNumThreads(1)). CPU time (of the "
           "benchmark thread) is the per-frame cost; wall time includes waiting for the shared cores.", ""]
    return out + _speed_section(data) + _goal_lines(data, g) + _accuracy_section(data) + _experiments(data)
