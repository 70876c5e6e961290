#!/usr/bin/env bash
# Prints the stereo section of bench/RESULTS.md: speed at 250x250x64 and Middlebury accuracy, ours
# against OpenCV StereoSGBM / StereoBM measured in this same run. Usage: report.sh BUILD_DIR
set -euo pipefail
build=${1:?usage: report.sh BUILD_DIR}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$build/bench/bench_stereo_stereo" --benchmark_min_time=0.3 --benchmark_format=json >"$tmp/speed.json" 2>/dev/null
"$build/bench/bench_stereo_middlebury" --benchmark_format=json >"$tmp/mb.json" 2>/dev/null || true
"$build/bench/bench_stereo_gcp_experiment" --benchmark_format=json >"$tmp/gcp.json" 2>/dev/null
python3 - "$tmp/speed.json" "$tmp/mb.json" "$tmp/gcp.json" <<'PY'
import json, sys
speed = json.load(open(sys.argv[1]))
try:
    mb = json.load(open(sys.argv[2]))
except Exception:
    mb = {"benchmarks": []}
ctx = speed["context"]
print("### stereo (census + GCP MRF, BP and graph cuts)\n")
print(f"Host: {ctx.get('num_cpus')} CPUs @ {ctx.get('mhz_per_cpu')} MHz, load {ctx.get('load_avg')}; "
      "one thread everywhere (OpenCV setNumThreads(1)). CPU time is the per-frame cost; wall time "
      "includes waiting for the shared cores.\n")
print("| benchmark (250x250, 64 labels) | CPU ms/frame | wall ms/frame | fps (CPU) | CPU time / StereoSGBM HH | peak RSS MB |")
print("|---|---|---|---|---|---|")
rows = {b["name"].split("/")[0]: b for b in speed["benchmarks"] if "error_occurred" not in b}
def ms(b, k): return b[k] * {"ms": 1, "us": 1e-3, "ns": 1e-6, "s": 1e3}[b["time_unit"]]
peer = rows.get("BM_Stereo_OpenCVSGBM_HH")
for name, b in rows.items():
    cpu, wall = ms(b, "cpu_time"), ms(b, "real_time")
    ratio = f"{cpu / ms(peer, 'cpu_time'):.2f}" if peer else "-"
    rss = f"{b['peak_MB']:.0f}" if "peak_MB" in b else ""
    print(f"| {name} | {cpu:.1f} | {wall:.1f} | {1000 / cpu:.1f} | {ratio} | {rss} |")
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
print("Fig. 3.20 in numbers: simulated slanted plane with a binary pattern, noise sigma = 0.16, single-scale BP, "
      "GCPs from ground truth in 12 clustered patches (no decoder yet), speckle removal only:\n")
print("| setting | GCPs | bad > 1 px % | RMS px | CPU ms |")
print("|---|---|---|---|---|")
for b in gcp["benchmarks"]:
    print(f"| {b['name'].split('/')[1]} | {b['gcps']:.0f} | {b['bad_percent']:.2f} | {b['rms_px']:.2f} | {ms(b, 'cpu_time'):.0f} |")
PY
