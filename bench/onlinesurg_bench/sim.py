"""sim: the ray-traced NanEye stereo pair (bench_sim_render) and Table 3.3 of pattern decoding on
the simulated plane (`onlinesurg experiment decoding --json`, all phases and one phase)."""
from . import common

TITLE = "sim"
FLAGS = ["--benchmark_min_time=1", "--benchmark_repetitions=3", "--benchmark_report_aggregates_only=true"]
_TISSUE = "BM_Sim_RenderStereo/tissue/"
_TRACE = "BM_Sim_TraceOnly/tissue/"


def measure(build):
    load_before = common.load_average()[0]
    render = common.run_benchmark(f"{build}/bench/bench_sim_render", *FLAGS)
    load_after = common.load_average()[0]
    cli = f"{build}/tools/onlinesurg"
    return {"render": render, "load_before": load_before, "load_after": load_after, "cores": common.cores(),
            "decoding_all_phases": common.run_json([cli, "experiment", "decoding", "--json", "-q"]),
            "decoding_one_phase": common.run_json([cli, "experiment", "decoding", "--single-phase", "--json", "-q"])}


def _ms(b, key):
    return common.time_in(b, "ms", key)


def _find(runs, family, **counters):
    for b in runs.family(family):
        if all(b.get(k) == v for k, v in counters.items()):
            return b
    return None


def _render_section(data, g):
    runs = common.Runs(data["render"], aggregate="median")
    out = ["### Simulator (sim): ray-traced NanEye stereo pair with projector", "",
           f"One run of `bench_sim_render` (median of 3 repetitions); {data['cores']} cores, load average "
           f"{data['load_before']} before / {data['load_after']} after (the machine is shared: wall time includes "
           "waiting for a core; CPU time is that of the calling thread only).", ""]
    rows = []
    for name, b in runs.by_name.items():
        rpf, rps = b.get("rays_per_frame"), b.get("rays_per_s")
        single = b.get("render_threads") == 1 and rpf
        rows.append([f"`{name}`", f"{_ms(b, 'real_time'):.1f}", f"{_ms(b, 'cpu_time'):.1f}",
                     "" if rpf is None else f"{rpf/1e6:.3f} M", "" if rps is None else f"{rps/1e6:.2f} M",
                     f"{rpf / (_ms(b, 'cpu_time') / 1e3) / 1e6:.2f} M" if single else ""])
    out += common.table(["benchmark", "wall ms", "CPU ms (main thread)", "rays/frame", "rays/s (wall)",
                         "rays/s per CPU s (single-threaded rows)"], rows, ["---"] + ["---:"] * 5)
    out.append("")
    t1, t2 = _find(runs, _TISSUE, render_threads=1), _find(runs, _TISSUE, render_threads=2)
    tr0, tr1 = _find(runs, _TRACE, batch=0), _find(runs, _TRACE, batch=1)
    goal = g["render_pair_2_cores"]
    if t1 and t2:
        wall2, cpu1 = _ms(t2, "real_time"), _ms(t1, "cpu_time")
        out += [f"- Goal: tissue pair, 4 rays/px, projector + shadows + ground truth, {goal.bound()} on 2 cores: "
                f"measured {wall2:.1f} ms wall with 2 threads on the loaded machine ({wall2/goal.value:.2f}x the goal: "
                f"{goal.verdict(wall2)}); one thread needs {cpu1:.1f} ms of CPU per frame, so with both cores free a "
                f"frame would take about {cpu1/2:.1f} ms (derived: measured CPU ms / 2, assuming perfect scaling; "
                f"{cpu1/2/goal.value:.2f}x the goal).",
                f"- Speed-up 2 threads vs 1 (wall, loaded machine): {_ms(t1, 'real_time')/wall2:.2f}x."]
    if tr0 and tr1:
        out.append(f"- Primary rays only, one thread, CPU time: ray streams (`intersect_batch`, as the renderer uses) "
                   f"{_ms(tr1, 'cpu_time'):.1f} ms vs one `intersect` per ray {_ms(tr0, 'cpu_time'):.1f} ms "
                   f"({_ms(tr0, 'cpu_time')/_ms(tr1, 'cpu_time'):.2f}x).")
    if t1 and tr1:
        out.append(f"- Full pipeline ({t1['rays_per_frame']/1e6:.2f} M rays/frame: 2x250x250x4 camera rays, shadow "
                   f"rays, 3x250x250 ground-truth rays + their shadow rays, shading, noise) vs the bare primary-ray "
                   f"streams ({tr1['rays_per_frame']/1e6:.2f} M rays): "
                   f"{_ms(t1, 'cpu_time')/_ms(tr1, 'cpu_time'):.2f}x the CPU time.")
    return out


def _at_or_above(row, goal):
    ref = row.get("reference")
    return bool(ref) and goal.met(row["cells_correct"] - ref["decoded"])


def _decoding_section(data, g):
    all_rows, one_rows = data["decoding_all_phases"], data["decoding_one_phase"]
    goal = g["decoded_vs_dissertation"]
    out = ["", "#### Table 3.3: pattern decoding on the simulated plane at 1 cm (`onlinesurg experiment decoding --json`)",
           "", f"125x125 pattern, 7x7 words, one pattern per d (generator seed {all_rows['pattern_seed']}), NanEye rig "
           "and lens on cameras and projector, 4 rays/px; decoded = distinct pattern cells decoded *correctly* "
           "(checked against the simulator's exact cell map; % of 15,625 cells as in ERRATA). 'one phase' is the "
           "plain decoder, 'all phases' decodes at the 4 sampling phases of the 2x2 blocks "
           "(`pattern::decode_all_phases`, the experiment's default). Level 2 is a quarter of the level-1 projector "
           "intensity (I = 20 vs 80, an assumption: the text gives no number).", ""]
    rows = []
    for a, o in zip(all_rows["rows"], one_rows["rows"]):
        ref = a.get("reference", {})
        rows.append([a["min_distance"], f"{a['noise_sigma']:.2f}", a["brightness_level"],
                     f"{a['projector_rotation_deg']:.1f}", ref.get("decoded", ""), ref.get("percent", ""),
                     o["cells_correct"], f"{o['percent_correct']:.2f}", f"**{a['cells_correct']}**",
                     f"{a['percent_correct']:.2f}", a["cells_wrong"], f"{100 * a['agreement']:.2f} %"])
    out += common.table(["d_H", "noise σ", "level", "rotation °", "dissertation", "%", "ours, one phase", "%",
                         "ours, all phases", "%", "wrong cells", "agreement"], rows, ["---:"] * 12)
    above = sum(_at_or_above(a, goal) for a in all_rows["rows"])
    above_one = sum(_at_or_above(o, goal) for o in one_rows["rows"])
    out += ["", f"- Goal: every row at or above the dissertation's count: {above} of {len(all_rows['rows'])} rows "
            f"(all phases: {common.met_text(above == len(all_rows['rows']))}); one phase: {above_one}."]
    short = [a for a in all_rows["rows"] if a.get("reference") and not _at_or_above(a, goal)]
    if short:
        kinds = sorted({(a["noise_sigma"], a["brightness_level"]) for a in short})
        steps = [a["signal_step"] for a in short]
        level1 = [a["signal_step"] for a in all_rows["rows"] if a["brightness_level"] == 1]
        snr = [a["signal_step"] / (a["noise_sigma"] / 2) for a in short]
        out.append(f"- Rows short of it: {len(short)}, all with (noise σ, level) in {kinds}. Measured lit-minus-dark "
                   f"radiance step in those rows: {min(steps):.3f}..{max(steps):.3f} (mean over the visible pattern; "
                   f"level 1: {min(level1):.3f}...{max(level1):.3f}), {min(snr):.2f}..{max(snr):.2f} times the row's "
                   "σ/2 (the noise after the 2x2 average).")
    out.append(f"- Experiment wall time: {all_rows['seconds']:.1f} s for {len(all_rows['rows'])} renderings and "
               "decodings (all phases).")
    return out


def render(data, goals):
    g = goals["sim"]
    return _render_section(data, g) + _decoding_section(data, g)
