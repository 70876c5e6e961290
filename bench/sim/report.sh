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
print("| benchmark | wall ms | CPU ms (main thread) | rays/frame | rays/s (wall) |")
print("|---|---:|---:|---:|---:|")
for name, b in rows.items():
    rpf = b.get("rays_per_frame")
    rps = b.get("rays_per_s")
    print(f"| `{name}` | {ms(b,'real_time'):.1f} | {ms(b,'cpu_time'):.1f} | "
          f"{'' if rpf is None else f'{rpf/1e6:.3f} M'} | {'' if rps is None else f'{rps/1e6:.2f} M'} |")
print()
t1 = rows.get("BM_Sim_RenderStereo/tissue/250x250x4/threads:1/real_time") or rows.get("BM_Sim_RenderStereo/tissue/250x250x4/threads/1/real_time")
t2 = rows.get("BM_Sim_RenderStereo/tissue/250x250x4/threads:2/real_time") or rows.get("BM_Sim_RenderStereo/tissue/250x250x4/threads/2/real_time")
tr = rows.get("BM_Sim_TraceOnly/tissue/250x250x4/real_time")
if t1 and t2:
    print(f"- Goal: tissue pair, 4 rays/px, projector + shadows + ground truth, <= 100 ms on 2 cores: "
          f"measured {ms(t2,'real_time'):.1f} ms wall with 2 threads "
          f"({ms(t2,'real_time')/100:.2f}x the goal); one thread needs {ms(t1,'cpu_time'):.1f} ms of CPU per frame, "
          f"i.e. {ms(t1,'cpu_time')/2:.1f} ms per frame if both cores were free "
          f"({ms(t1,'cpu_time')/2/100:.2f}x the goal).")
    print(f"- Speed-up 2 threads vs 1 (wall): {ms(t1,'real_time')/ms(t2,'real_time'):.2f}x.")
if t1 and tr:
    print(f"- Full pipeline vs bare Embree/analytic casting of the same primary rays (one thread, rays/s): "
          f"{t1['rays_per_s']/tr['rays_per_s']:.2f}x (the pipeline traces {t1['rays_per_frame']/1e6:.2f} M rays per frame: "
          "2x250x250x4 camera rays, shadow rays, and 3x250x250 ground-truth rays).")
PY
