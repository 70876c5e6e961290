#!/usr/bin/env bash
# Prints the tracking section of bench/RESULTS.md from a fresh run of bench_tracking_tracker.
# Usage: bench/tracking/report.sh BUILD_DIR   (about 2-3 minutes on a shared 2-core machine)
set -euo pipefail
build=${1:?usage: report.sh BUILD_DIR}
bin="$build/bench/bench_tracking_tracker"
alloc="$build/bench/bench_tracking_allocation"
for b in "$bin" "$alloc"; do
  [ -x "$b" ] || { echo "missing $b (build with ONLINESURG_BUILD_BENCH=ON)" >&2; exit 1; }
done
json=$(mktemp)
json2=$(mktemp)
trap 'rm -f "$json" "$json2"' EXIT
"$bin" --benchmark_format=json >"$json" 2>/dev/null
"$alloc" --benchmark_format=json >"$json2" 2>/dev/null
python3 - "$json" "$json2" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
b = d["benchmarks"]
allocs = json.load(open(sys.argv[2]))["benchmarks"]
joint = [x for x in b if x["name"].startswith("BM_Tracking_JointSpaceSequence")]
hyb = [x for x in b if x["name"].startswith("BM_Tracking_HybridSequence")]
peers = [x for x in b if "OpenCv" in x["name"]]
ccd = [x for x in b if x["name"].startswith("BM_Tracking_CcdFit")]
ctx = d.get("context", {})
print("### Tracking (hybrid kinematics + CCD, Sec. 3.2)")
print()
print(f"Synthetic PAL sequences, 720x576, {int(hyb[0]['frames']) if hyb else 0} frames each "
      "(sudden direction changes, one full occlusion, one exit from the view), kinematic prediction "
      "biased by 10-40 px; `bench_tracking_tracker`, one OpenCV thread, "
      f"{ctx.get('num_cpus', '?')} CPUs shared with other jobs. fps = frames / wall time of `track()`; "
      "fps (CPU) = frames / thread CPU time. Rendering is not timed.")
print()
print("| shaft colour | fps | fps (CPU) | tip mean [px] | median | p95 | shaft end mean [px] | prediction only [px] | improvement | losses | recoveries | worst recovery [frames] |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for x in hyb:
    print(f"| {x.get('label','')} | {x['fps']:.0f} | {x['fps_cpu']:.0f} | {x['tip_mean_px']:.2f} | {x['tip_median_px']:.2f} | "
          f"{x['tip_p95_px']:.2f} | {x['end_mean_px']:.2f} | {x['prediction_mean_px']:.2f} | {x['improvement']:.1f}x | "
          f"{int(x['losses'])} | {int(x['recoveries'])} | {int(x['worst_recovery_frames'])} |")
print()
if hyb:
    ok_fps = min(x["fps_cpu"] for x in hyb)
    worst_tip = max(x["tip_mean_px"] for x in hyb)
    worst_imp = min(x["improvement"] for x in hyb)
    worst_rec = max(x["worst_recovery_frames"] for x in hyb)
    print(f"Goals: >= 200 fps on one core: slowest colour {ok_fps:.0f} fps (CPU), {min(x['fps'] for x in hyb):.0f} fps (wall); "
          f"mean tip error <= 3 px: worst {worst_tip:.2f} px; >= 5x better than the prediction: worst {worst_imp:.1f}x; "
          f"recovery within 5 frames: worst {int(worst_rec)} frames.")
    print()
if peers:
    ref = next((x for x in hyb if x.get("label") == "dark-grey"), None)
    print("Same run, dark-grey sequence, OpenCV contrib trackers started on the first frame's ground-truth box around the tip:")
    print()
    print("| tracker | fps | fps (CPU) | tip mean [px] | median | p95 | failed updates | hybrid is faster (CPU) | hybrid error ratio |")
    print("|---|---|---|---|---|---|---|---|---|")
    if ref:
        print(f"| hybrid (this) | {ref['fps']:.0f} | {ref['fps_cpu']:.0f} | {ref['tip_mean_px']:.2f} | {ref['tip_median_px']:.2f} | {ref['tip_p95_px']:.2f} | - | 1.0x | 1.0x |")
    for x in peers:
        name = "CSRT" if "CSRT" in x["name"] else "KCF"
        speed = f"{ref['fps_cpu'] / x['fps_cpu']:.1f}x" if ref else "-"
        err = f"{x['tip_mean_px'] / ref['tip_mean_px']:.0f}x lower" if ref else "-"
        print(f"| OpenCV {name} | {x['fps']:.0f} | {x['fps_cpu']:.0f} | {x['tip_mean_px']:.2f} | {x['tip_median_px']:.2f} | {x['tip_p95_px']:.2f} | {int(x['failed_updates'])} | {speed} | {err} |")
    print()
for x in ccd:
    print(f"One CCD fit (8 px / 3 deg off, {x['name']}): {x['cpu_time']:.0f} us CPU, {x['real_time']:.0f} us wall per fit.")
    print()
if joint:
    print("Same run, prediction from joint readings (`SyntheticOptions::joint_space`): a 6-joint arm + the 4 EndoWrist-like "
          "joints of the needle driver and a 6-joint camera arm, posed by inverse kinematics along the same motion; the tracker "
          "gets the forward kinematics (3.3)-(3.5) of a robot description whose base-to-base transform is off by 0.4 deg and "
          "2 mm (plus 1e-4 rad encoder noise):")
    print()
    print("| shaft colour | fps | fps (CPU) | tip mean [px] | median | p95 | shaft end mean [px] | prediction only [px] | improvement | losses | recoveries | worst recovery [frames] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for x in joint:
        print(f"| {x.get('label','')} | {x['fps']:.0f} | {x['fps_cpu']:.0f} | {x['tip_mean_px']:.2f} | {x['tip_median_px']:.2f} | "
              f"{x['tip_p95_px']:.2f} | {x['end_mean_px']:.2f} | {x['prediction_mean_px']:.2f} | {x['improvement']:.1f}x | "
              f"{int(x['losses'])} | {int(x['recoveries'])} | {int(x['worst_recovery_frames'])} |")
    print()
if allocs:
    print("Heap allocations inside `track()` (`bench_tracking_allocation`: malloc/calloc/realloc/posix_memalign interposed, "
          "so operator new and cv::fastMalloc are both counted), 250-frame dark-grey sequences:")
    print()
    print("| prediction | steady tracked frames | allocations / steady frame | max in a steady frame | loss / re-init frames | allocations / loss frame |")
    print("|---|---|---|---|---|---|")
    for x in allocs:
        print(f"| {x.get('label','')} | {int(x['steady_frames'])} | {x['allocs_per_steady_frame']:.2f} | {int(x['max_allocs_steady_frame'])} | "
              f"{int(x['lost_frames'])} | {x['allocs_per_lost_frame']:.1f} |")
    print()
    print("Steady frames: status tracking after the first 10 frames (buffers grow during the first frames); loss frames run "
          "the re-initialisation (octree recall, global HSV search), which still allocates.")
PY
