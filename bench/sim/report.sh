#!/usr/bin/env bash
# Prints the simulator's section of bench/RESULTS.md from one run of its benchmark programs.
# Usage: bench/sim/report.sh BUILD_DIR   (about 45 s)
set -euo pipefail
build="${1:?usage: report.sh BUILD_DIR}"
bin="$build/bench/bench_sim_render"
[ -x "$bin" ] || { echo "no $bin (build the release preset first)" >&2; exit 1; }
json="$(mktemp)"
trap 'rm -f "$json"' EXIT
load_before="$(cut -d' ' -f1 /proc/loadavg)"
"$bin" --benchmark_min_time=1 --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_format=json >"$json" 2>/dev/null
load_after="$(cut -d' ' -f1 /proc/loadavg)"
python3 - "$json" "$load_before" "$load_after" "$(nproc)" <<'PY'
import json, sys
data = json.load(open(sys.argv[1]))
rows = {}
for b in data["benchmarks"]:
    if b.get("aggregate_name") != "median":
        continue
    rows[b["run_name"]] = b
def ms(b, key):
    scale = {"ms": 1.0, "us": 1e-3, "ns": 1e-6, "s": 1e3}[b["time_unit"]]
    return b[key] * scale
print("### Simulator (sim): ray-traced NanEye stereo pair with projector")
print()
print(f"One run of `bench_sim_render` (median of 3 repetitions); {sys.argv[4]} cores, load average "
      f"{sys.argv[2]} before / {sys.argv[3]} after (the machine is shared: wall time includes waiting for a core; "
      "CPU time is that of the calling thread only).")
print()
print("| benchmark | wall ms | CPU ms (main thread) | rays/frame | rays/s (wall) | rays/s per CPU s (single-threaded rows) |")
print("|---|---:|---:|---:|---:|---:|")
def get(*names):
    for n in names:
        if n in rows:
            return rows[n]
    return None
for name, b in rows.items():
    rpf = b.get("rays_per_frame")
    rps = b.get("rays_per_s")
    single = ("threads/1" in name or "threads:1" in name or "TraceOnly" in name) and rpf
    cpu_rate = f"{rpf / (ms(b,'cpu_time') / 1e3) / 1e6:.2f} M" if single else ""
    print(f"| `{name}` | {ms(b,'real_time'):.1f} | {ms(b,'cpu_time'):.1f} | "
          f"{'' if rpf is None else f'{rpf/1e6:.3f} M'} | {'' if rps is None else f'{rps/1e6:.2f} M'} | {cpu_rate} |")
print()
t1 = rows.get("BM_Sim_RenderStereo/tissue/250x250x4/threads:1/real_time") or rows.get("BM_Sim_RenderStereo/tissue/250x250x4/threads/1/real_time")
t2 = rows.get("BM_Sim_RenderStereo/tissue/250x250x4/threads:2/real_time") or rows.get("BM_Sim_RenderStereo/tissue/250x250x4/threads/2/real_time")
if t1 and t2:
    print(f"- Goal: tissue pair, 4 rays/px, projector + shadows + ground truth, <= 100 ms on 2 cores: "
          f"measured {ms(t2,'real_time'):.1f} ms wall with 2 threads on the loaded machine "
          f"({ms(t2,'real_time')/100:.2f}x the goal); one thread needs {ms(t1,'cpu_time'):.1f} ms of CPU per frame, "
          f"so with both cores free a frame would take about {ms(t1,'cpu_time')/2:.1f} ms "
          f"(derived: measured CPU ms / 2, assuming perfect scaling; {ms(t1,'cpu_time')/2/100:.2f}x the goal).")
    print(f"- Speed-up 2 threads vs 1 (wall, loaded machine): {ms(t1,'real_time')/ms(t2,'real_time'):.2f}x.")
tr0 = get("BM_Sim_TraceOnly/tissue/250x250x4/batch/0/real_time", "BM_Sim_TraceOnly/tissue/250x250x4/batch:0/real_time")
tr1 = get("BM_Sim_TraceOnly/tissue/250x250x4/batch/1/real_time", "BM_Sim_TraceOnly/tissue/250x250x4/batch:1/real_time")
if tr0 and tr1:
    print(f"- Primary rays only, one thread, CPU time: ray streams (`intersect_batch`, as the renderer uses) "
          f"{ms(tr1,'cpu_time'):.1f} ms vs one `intersect` per ray {ms(tr0,'cpu_time'):.1f} ms "
          f"({ms(tr0,'cpu_time')/ms(tr1,'cpu_time'):.2f}x).")
if t1 and tr1:
    print(f"- Full pipeline ({t1['rays_per_frame']/1e6:.2f} M rays/frame: 2x250x250x4 camera rays, shadow rays, "
          f"3x250x250 ground-truth rays + their shadow rays, shading, noise) vs the bare primary-ray streams "
          f"({tr1['rays_per_frame']/1e6:.2f} M rays): {ms(t1,'cpu_time')/ms(tr1,'cpu_time'):.2f}x the CPU time.")
PY

# Table 3.3 side by side: `onlinesurg experiment decoding`, with the decoder at all sampling phases
# (the default) and at one phase (the plain decoder).
cli="$build/tools/onlinesurg"
[ -x "$cli" ] || { echo "no $cli (build the release preset first)" >&2; exit 1; }
all_json="$(mktemp)"; one_json="$(mktemp)"
trap 'rm -f "$json" "$all_json" "$one_json"' EXIT
"$cli" experiment decoding --json -q >"$all_json"
"$cli" experiment decoding --single-phase --json -q >"$one_json"
python3 - "$all_json" "$one_json" <<'PY'
import json, sys
all_rows = json.load(open(sys.argv[1]))
one_rows = json.load(open(sys.argv[2]))
print()
print("#### Table 3.3: pattern decoding on the simulated plane at 1 cm (`onlinesurg experiment decoding --json`)")
print()
print(f"125x125 pattern, 7x7 words, one pattern per d (generator seed {all_rows['pattern_seed']}), NanEye rig and lens on "
      "cameras and projector, 4 rays/px; decoded = distinct pattern cells decoded *correctly* (checked "
      "against the simulator's exact cell map; % of 15,625 cells as in ERRATA). 'one phase' is the plain "
      "decoder, 'all phases' decodes at the 4 sampling phases of the 2x2 blocks (`pattern::decode_all_phases`, "
      "the experiment's default).")
print()
print("| d_H | noise σ | level | rotation ° | dissertation | % | ours, one phase | % | ours, all phases | % | wrong cells | agreement |")
print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
above = 0
for a, o in zip(all_rows["rows"], one_rows["rows"]):
    ref = a.get("reference", {})
    if ref and a["cells_correct"] >= ref["decoded"]:
        above += 1
    print(f"| {a['min_distance']} | {a['noise_sigma']:.2f} | {a['brightness_level']} | {a['projector_rotation_deg']:.1f} | "
          f"{ref.get('decoded', '')} | {ref.get('percent', '')} | {o['cells_correct']} | {o['percent_correct']:.2f} | "
          f"**{a['cells_correct']}** | {a['percent_correct']:.2f} | {a['cells_wrong']} | {100 * a['agreement']:.2f} % |")
print()
print(f"- Goal: every row at or above the dissertation's count: {above} of {len(all_rows['rows'])} rows "
      f"(all phases); one phase: {sum(1 for o in one_rows['rows'] if o.get('reference') and o['cells_correct'] >= o['reference']['decoded'])}.")
short = [a for a in all_rows["rows"] if a.get("reference") and a["cells_correct"] < a["reference"]["decoded"]]
if short:
    kinds = sorted({(a["noise_sigma"], a["brightness_level"]) for a in short})
    steps = [a["signal_step"] for a in short]
    print(f"- Rows short of it: {len(short)}, all with (noise σ, level) in {kinds}. Level 2 is a quarter of the "
          "level-1 intensity here (I = 20 vs 80; an assumption, the text gives no number). Measured lit-minus-dark "
          f"radiance step in those rows: {min(steps):.3f}..{max(steps):.3f} (mean over the visible pattern; level 1: "
          f"{min(a['signal_step'] for a in all_rows['rows'] if a['brightness_level'] == 1):.3f}..."
          f"{max(a['signal_step'] for a in all_rows['rows'] if a['brightness_level'] == 1):.3f}), against σ = 0.15 "
          "per pixel (σ/2 after the 2x2 average): too many flipped bits per 49-bit word for t = 3 corrections. "
          "The dissertation's level 2 must have kept a higher signal-to-noise ratio.")
print(f"- Experiment wall time: {all_rows['seconds']:.1f} s for {len(all_rows['rows'])} renderings and decodings (all phases).")
PY
