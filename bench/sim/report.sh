#!/usr/bin/env bash
# Prints the simulator's section of bench/RESULTS.md from one run of its benchmark programs.
# Usage: bench/sim/report.sh BUILD_DIR   (about 30 s)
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
