#!/usr/bin/env bash
# Prints the stereo section of bench/RESULTS.md: speed and memory at 250x250x64, the BP kernels,
# batch-mode memory, Middlebury accuracy and Fig. 3.20, ours against OpenCV StereoSGBM / StereoBM
# measured in this same run. Every number printed is measured by this run. Usage: report.sh BUILD_DIR
set -euo pipefail
build=${1:?usage: report.sh BUILD_DIR}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
bench="$build/bench/bench_stereo_stereo"
cli="$build/tools/onlinesurg"
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
# Peak RSS of one 250x250x64 census + BP problem in a process of its own.
"$bench" --benchmark_filter='^BM_Stereo_CensusBP/' --benchmark_min_time=0.3 --benchmark_format=json >"$tmp/mem.json" 2>/dev/null
"$bench" --benchmark_min_time=0.3 --benchmark_format=json >"$tmp/speed.json" 2>/dev/null
# Batch mode: the same CLI run on 2 and on 10 pairs (one worker), peak RSS of each process.
: >"$tmp/batch.txt"
if [ -x "$cli" ] && [ -x /usr/bin/time ]; then
  "$cli" simulate --scene tissue --distance 8 -o "$tmp/sim" -q >/dev/null
  /usr/bin/time -f "%M" -o "$tmp/time0" "$cli" stereo --help >/dev/null 2>&1 || true
  echo "0 $(cat "$tmp/time0") - -" >>"$tmp/batch.txt"
  for n in 2 10; do
    mkdir -p "$tmp/pairs$n"
    for i in $(seq 1 "$n"); do
      cp "$tmp/sim/left.png" "$tmp/pairs$n/p${i}_left.png"
      cp "$tmp/sim/right.png" "$tmp/pairs$n/p${i}_right.png"
    done
    /usr/bin/time -f "%M %e %U" -o "$tmp/time$n" "$cli" stereo --pairs "$tmp/pairs$n" -o "$tmp/out$n" --jobs 1 -q >/dev/null 2>&1 || true
    echo "$n $(cat "$tmp/time$n")" >>"$tmp/batch.txt"
  done
fi
"$build/bench/bench_stereo_middlebury" --benchmark_format=json >"$tmp/mb.json" 2>/dev/null || true
"$build/bench/bench_stereo_gcp_experiment" --benchmark_format=json >"$tmp/gcp.json" 2>/dev/null
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
python3 - "$tmp/speed.json" "$tmp/mb.json" "$tmp/gcp.json" "$tmp/mem.json" "$tmp/batch.txt" "$load_before" "$load_after" <<'PY'
import json, sys
speed = json.load(open(sys.argv[1]))
try:
    mb = json.load(open(sys.argv[2]))
except Exception:
    mb = {"benchmarks": []}
mem = json.load(open(sys.argv[4]))
batch = [l.split() for l in open(sys.argv[5]) if l.strip()]
ctx = speed["context"]
print("### stereo (census + GCP MRF, BP and graph cuts)\n")
print(f"Host: {ctx.get('num_cpus')} CPUs @ {ctx.get('mhz_per_cpu')} MHz, load average {sys.argv[6]} before / "
      f"{sys.argv[7]} after; one thread everywhere (OpenCV setNumThreads(1)). CPU time (of the benchmark "
      "thread) is the per-frame cost; wall time includes waiting for the shared cores.\n")
def ms(b, k): return b[k] * {"ms": 1, "us": 1e-3, "ns": 1e-6, "s": 1e3}[b["time_unit"]]
ok = lambda c: "met" if c else "NOT met"
rows = {}
for b in speed["benchmarks"]:
    if b.get("error_occurred"):
        continue
    rows[b["name"].split("/")[0] + ("/" + b["label"] if b["name"].startswith("BM_Stereo_BPKernel") else "")] = b
peer = rows.get("BM_Stereo_OpenCVSGBM_HH")
print("| benchmark (250x250, 64 labels) | kernel | CPU ms/frame | wall ms/frame | fps (CPU) | CPU time / StereoSGBM HH |")
print("|---|---|---|---|---|---|")
for name, b in rows.items():
    if name.startswith("BM_Stereo_BPKernel"):
        continue
    cpu, wall = ms(b, "cpu_time"), ms(b, "real_time")
    ratio = f"{cpu / ms(peer, 'cpu_time'):.2f}" if peer else "-"
    print(f"| {name} | {b.get('label', '')} | {cpu:.1f} | {wall:.1f} | {1000 / cpu:.1f} | {ratio} |")
print()
print("BP alone (same problem, 4 levels x 8 iterations), each kernel; all give identical labels "
      "(test BeliefPropagation.FastKernelsMatchReferenceExactly):\n")
print("| kernel | CPU ms | speed-up vs reference |")
print("|---|---|---|")
ref = rows.get("BM_Stereo_BPKernel/reference")
for name, b in rows.items():
    if name.startswith("BM_Stereo_BPKernel"):
        su = f"{ms(ref, 'cpu_time') / ms(b, 'cpu_time'):.1f}x" if ref else "-"
        print(f"| {b['label']} | {ms(b, 'cpu_time'):.1f} | {su} |")
for b in speed["benchmarks"]:
    if b["name"].startswith("BM_Stereo_BPKernel") and b.get("error_occurred"):
        print(f"| {b['name'].split('/')[-1]} | skipped: {b.get('error_message', '')} | |")
print()
cbp = rows.get("BM_Stereo_CensusBP")
gc = rows.get("BM_Stereo_CensusExpansion")
peak = [b for b in mem["benchmarks"] if "peak_MB" in b]
if cbp:
    cpu = ms(cbp, "cpu_time")
    print(f"- Goal >= 40 frames/s on one core for census + BP (<= 25 ms CPU per frame): {cpu:.1f} ms = "
          f"{1000 / cpu:.1f} fps ({ok(cpu <= 25)}); {cpu / ms(peer, 'cpu_time'):.2f}x the CPU time of OpenCV "
          f"StereoSGBM HH ({ms(peer, 'cpu_time'):.1f} ms) in the same run." if peer else "")
if peak:
    mbv = peak[0]["peak_MB"]
    print(f"- Goal peak memory <= 64 MB for a 250x250x64 problem: {mbv:.1f} MB peak RSS of a process that "
          f"only runs census + BP on it (the whole process: binary, libraries, images) ({ok(mbv <= 64)}).")
if gc:
    print(f"- Goal alpha-expansion <= 1.5 s on the same problem: {ms(gc, 'cpu_time') / 1000:.2f} s CPU "
          f"({ok(ms(gc, 'cpu_time') <= 1500)}).")
if len(batch) == 3:
    (_, m0, _, _), (n1, m1, e1, u1), (n2, m2, e2, u2) = batch
    m0, m1, m2 = int(m0) / 1024, int(m1) / 1024, int(m2) / 1024
    print(f"- Batch mode (`onlinesurg stereo --pairs DIR --jobs 1`, full pipeline per pair, both views + "
          f"refinement + PFM/PNG output; the CLI alone, `stereo --help`, peaks at {m0:.1f} MB with all "
          f"libraries loaded): peak RSS "
          f"{m1:.1f} MB for {n1} pairs ({u1} s CPU), {m2:.1f} MB for {n2} pairs ({u2} s CPU): "
          f"{(m2 - m1):+.1f} MB ({ok(m2 <= m1 * 1.05 + 2)} that memory does not grow with the number of pairs).")
print()
if mb["benchmarks"]:
    print("Middlebury, bad pixels > 1 px over all pixels with known GT (invalid = bad; peers' holes filled "
          "with our fill_gaps), one parameter set for both scenes:\n")
    print("| method | scene | bad > 1 px % | RMS px | CPU ms |")
    print("|---|---|---|---|---|")
    names = {"BM_Stereo_Middlebury_Ours/bp": "ours census+BP", "BM_Stereo_Middlebury_Ours/gc": "ours census+alpha-expansion",
             "BM_Stereo_Middlebury_SGBM": "OpenCV StereoSGBM HH (block 3)", "BM_Stereo_Middlebury_BM": "OpenCV StereoBM (block 9)"}
    for b in mb["benchmarks"]:
        if "error_occurred" in b and b["error_occurred"]:
            print(f"| {b['name']} | skipped: {b.get('error_message', '')} | | | |")
            continue
        key = "/".join(b["name"].split("/")[:-2]) if b["name"].startswith("BM_Stereo_Middlebury_Ours") else b["name"].split("/")[0]
        print(f"| {names.get(key, key)} | {b.get('label', '')} | {b['bad_percent']:.2f} | {b['rms_px']:.2f} | {ms(b, 'cpu_time'):.0f} |")
gcp = json.load(open(sys.argv[3]))
print()
print("Fig. 3.20 with a synthetic warp (bench_stereo_gcp_experiment): slanted plane with a binary pattern, "
      "noise sigma = 0.16, single-scale BP, GCPs from ground truth in 12 clustered patches, speckle removal only:\n")
print("| setting | GCPs | bad > 1 px % | RMS px | CPU ms |")
print("|---|---|---|---|---|")
for b in gcp["benchmarks"]:
    print(f"| {b['name'].split('/')[1]} | {b['gcps']:.0f} | {b['bad_percent']:.2f} | {b['rms_px']:.2f} | {ms(b, 'cpu_time'):.0f} |")
PY

# The same experiments on ray-traced NanEye pairs with GCPs decoded from the pattern, and BP vs
# graph cuts on one energy (`onlinesurg experiment gcp|optimizers --json`).
cli="$build/tools/onlinesurg"
if [ -x "$cli" ]; then
  e1="$(mktemp)"; e2="$(mktemp)"
  "$cli" experiment gcp --json -q >"$e1"
  "$cli" experiment optimizers --json -q >"$e2"
  python3 - "$e1" "$e2" <<'PY'
import json, sys
g = json.load(open(sys.argv[1]))
o = json.load(open(sys.argv[2]))
print()
print(f"Fig. 3.20 on the simulator (`onlinesurg experiment gcp --json`): {g['scene']} plane ({g['tilt_deg']:g}°) at "
      f"{g['distance_mm']:g} mm, noise σ = {g['noise_sigma']}, the default pattern, **{g['gcps']['count']} GCPs decoded** "
      "in both images (pattern::decode_all_phases, row check); evaluated where the truth is known and visible in the "
      "rectified right image:\n")
print("| setting | bad > 1 px % | RMS px | energy | s |")
print("|---|---|---|---|---|")
for r in g["runs"]:
    print(f"| {r['name']} | {r['bad_percent']:.2f} | {r['rms_px']:.3f} | {r['energy']:.0f} | {r['seconds']:.3f} |")
runs = {r["name"]: r for r in g["runs"]}
print()
print(f"- The text's claim, GCPs after 4 iterations beat smoothness alone after 8: "
      f"{'reproduced' if g['gcp_after_4_beats_smoothness_after_8'] else 'NOT reproduced'} "
      f"({runs['ad_4it_gcp']['bad_percent']:.2f} % vs {runs['ad_8it_smoothness_only']['bad_percent']:.2f} %).")
print()
print(f"BP vs α-expansion on the same energy (`onlinesurg experiment optimizers --json`): {o['scene']} at "
      f"{o['distance_mm']:g} mm, noise {o['noise_sigma']}, census, {o['gcps']} decoded GCPs where used; the "
      "energy is that of each optimiser's labels, accuracy after the default refinement (the simulated NanEye "
      "tissue scene with and without GCPs):\n")
print("| run | energy | bad > 1 px % | RMS px | s (wall, both views) |")
print("|---|---|---|---|---|")
for r in o["runs"]:
    print(f"| {r['name']} | {r['energy']:.0f} | {r['bad_percent']:.2f} | {r['rms_px']:.3f} | {r['seconds']:.3f} |")
PY
  rm -f "$e1" "$e2"
fi
