"""tracking: the hybrid kinematics + CCD tracker on synthetic PAL sequences against OpenCV's CSRT and
KCF (bench_tracking_tracker), on ray-traced laparoscope sequences (bench_tracking_rendered, issue 17)
and heap allocations inside track() (bench_tracking_allocation)."""
import os

from . import common

TITLE = "tracking"
# The rendered variants of issue 17, as bench_tracking_rendered labels them (kVariants): no
# highlights, highlights + motion blur, smoke, a tissue fold over the tip, a second instrument
# crossing in front of the tip.
RENDERED_VARIANTS = ["plain", "specular-blur", "smoke", "occlusion", "crossing"]
_SEQUENCE_HEADER = ["shaft colour", "fps", "fps (CPU)", "tip mean [px]", "median", "p95", "shaft end mean [px]",
                    "prediction only [px]", "improvement", "losses", "recoveries", "worst recovery [frames]"]


def measure(build):
    data = {"tracker": common.run_benchmark(f"{build}/bench/bench_tracking_tracker"),
            "allocation": common.run_benchmark(f"{build}/bench/bench_tracking_allocation")}
    rendered = f"{build}/bench/bench_tracking_rendered"
    if os.path.exists(rendered):
        data["rendered"] = common.run_benchmark(rendered)
    return data


def _rendered_ok(x, g):
    """Whether one rendered variant meets every rendered_* goal of bench/goals.json."""
    return (g["rendered_tip_mean"].met(x["tip_mean_px"]) and g["rendered_tip_p95"].met(x["tip_p95_px"])
            and g["rendered_improvement"].met(x["improvement"]) and g["rendered_fps_cpu"].met(x["fps_cpu"])
            and g["rendered_recovery_frames"].met(common.counter(x, "worst_recovery_frames")))


def _rendered(data, g):
    runs = common.Runs(data).rows
    hyb = [x for x in runs if x["name"].startswith("BM_Tracking_Rendered/")]
    peers = [x for x in runs if "CSRT" in x["name"] or "KCF" in x["name"]]
    if not hyb:
        return []
    out = ["Ray-traced laparoscope sequences (`sim::LaparoscopeSequence`, `track synth --render`): EndoWrist-like "
           "instrument mesh posed by the wrist chain, textured moist tissue, light at the scope, 720x576 through a "
           "wide-angle lens (k1 = -0.22) and undistorted for the tracker, prediction off by a 1.5 deg / 4 mm "
           f"calibration error; {common.counter(hyb[0], 'frames')} frames per variant, 1 sample per pixel; "
           "occlusion: a tissue fold passes over the tip; crossing: a second instrument of the same kind crosses in "
           "front of the tip (its shaft sweeps across the tip's line of sight); "
           "`bench_tracking_rendered`. Peers (OpenCV CSRT, KCF) on the same frames, started on the first frame's "
           "ground-truth box around the tip.", ""]
    rows = []
    for x in hyb:
        rows.append([x.get("label", ""), "hybrid (this)", f"{x['fps_cpu']:.0f}", f"{x['tip_mean_px']:.2f}",
                     f"{x['tip_p95_px']:.2f}", f"{x['prediction_mean_px']:.2f}", f"{x['improvement']:.1f}x",
                     f"{common.counter(x, 'occlusions')} / {common.counter(x, 'worst_recovery_frames')}",
                     common.met_text(_rendered_ok(x, g))])
    for x in peers:
        name = "OpenCV CSRT" if "CSRT" in x["name"] else "OpenCV KCF"
        rows.append([x.get("label", ""), name, f"{x['fps_cpu']:.0f}", f"{x['tip_mean_px']:.2f}",
                     f"{x['tip_p95_px']:.2f}", "-", "-", f"{common.counter(x, 'failed_updates')} failed updates",
                     "-"])
    out += common.table(["variant", "tracker", "fps (CPU)", "tip mean [px]", "p95", "prediction only [px]",
                         "improvement", "occlusions / worst recovery [frames]", "goals"], rows)
    measured = {x.get("label", "") for x in hyb}
    missing = [v for v in RENDERED_VARIANTS if v not in measured]
    if missing:
        out += ["", f"Not measured in this run (goals not met for them): {', '.join(missing)}."]
    return out + ["", f"Goals per variant (issue 17, bench/goals.json): mean tip error "
                  f"{g['rendered_tip_mean'].bound()}, p95 {g['rendered_tip_p95'].bound()}, "
                  f"{g['rendered_improvement'].bound()} better than the prediction, recovery within "
                  f"{g['rendered_recovery_frames'].value:g} frames of the end of every occlusion (tip error back "
                  f"within the p95 bound), {g['rendered_fps_cpu'].bound()} on one core.", ""]


def _sequence_table(runs):
    return common.table(_SEQUENCE_HEADER, [
        [x.get("label", ""), f"{x['fps']:.0f}", f"{x['fps_cpu']:.0f}", f"{x['tip_mean_px']:.2f}",
         f"{x['tip_median_px']:.2f}", f"{x['tip_p95_px']:.2f}", f"{x['end_mean_px']:.2f}",
         f"{x['prediction_mean_px']:.2f}", f"{x['improvement']:.1f}x", common.counter(x, "losses"),
         common.counter(x, "recoveries"), common.counter(x, "worst_recovery_frames")] for x in runs])


def _goals(hyb, g):
    fps, tip, imp, rec = g["fps_cpu"], g["tip_mean"], g["improvement"], g["recovery_frames"]
    slowest = min(x["fps_cpu"] for x in hyb)
    worst_tip = max(x["tip_mean_px"] for x in hyb)
    worst_imp = min(x["improvement"] for x in hyb)
    worst_rec = max(common.counter(x, "worst_recovery_frames") for x in hyb)
    return [f"Goals: {fps.bound()} on one core: slowest colour {slowest:.0f} fps (CPU), "
            f"{min(x['fps'] for x in hyb):.0f} fps (wall) ({fps.verdict(slowest)}); mean tip error {tip.bound()}: "
            f"worst {worst_tip:.2f} px ({tip.verdict(worst_tip)}); {imp.bound()} better than the prediction: worst "
            f"{worst_imp:.1f}x ({imp.verdict(worst_imp)}); recovery within {rec.value:g} frames: worst {worst_rec} "
            f"frames ({rec.verdict(worst_rec)}).", ""]


def _peers(peers, hyb):
    ref = next((x for x in hyb if x.get("label") == "dark-grey"), None)
    out = ["Same run, dark-grey sequence, OpenCV contrib trackers started on the first frame's ground-truth box "
           "around the tip:", ""]
    rows = []
    if ref:
        rows.append(["hybrid (this)", f"{ref['fps']:.0f}", f"{ref['fps_cpu']:.0f}", f"{ref['tip_mean_px']:.2f}",
                     f"{ref['tip_median_px']:.2f}", f"{ref['tip_p95_px']:.2f}", "-", "1.0x", "1.0x"])
    for x in peers:
        name = "CSRT" if "CSRT" in x["name"] else "KCF"
        rows.append([f"OpenCV {name}", f"{x['fps']:.0f}", f"{x['fps_cpu']:.0f}", f"{x['tip_mean_px']:.2f}",
                     f"{x['tip_median_px']:.2f}", f"{x['tip_p95_px']:.2f}", common.counter(x, "failed_updates"),
                     f"{ref['fps_cpu'] / x['fps_cpu']:.1f}x" if ref else "-",
                     f"{x['tip_mean_px'] / ref['tip_mean_px']:.0f}x lower" if ref else "-"])
    out += common.table(["tracker", "fps", "fps (CPU)", "tip mean [px]", "median", "p95", "failed updates",
                         "hybrid is faster (CPU)", "hybrid error ratio"], rows)
    return out + [""]


def _allocations(allocs):
    out = ["Heap allocations inside `track()` (`bench_tracking_allocation`: malloc/calloc/realloc/posix_memalign "
           "interposed, so operator new and cv::fastMalloc are both counted), 250-frame dark-grey sequences:", ""]
    out += common.table(["prediction", "steady tracked frames", "allocations / steady frame", "max in a steady frame",
                         "loss / re-init frames", "allocations / loss frame"],
                        [[x.get("label", ""), common.counter(x, "steady_frames"), f"{x['allocs_per_steady_frame']:.2f}",
                          common.counter(x, "max_allocs_steady_frame"), common.counter(x, "lost_frames"),
                          f"{x['allocs_per_lost_frame']:.1f}"] for x in allocs])
    return out + ["", "Steady frames: status tracking after the first 10 frames (buffers grow during the first "
                  "frames); loss frames run the re-initialisation (octree recall, global HSV search)."]


def render(data, goals):
    g = goals["tracking"]
    runs = common.Runs(data["tracker"])
    allocs = common.Runs(data["allocation"]).rows
    joint = runs.family("BM_Tracking_JointSpaceSequence")
    hyb = runs.family("BM_Tracking_HybridSequence")
    peers = [x for x in runs.rows if "OpenCv" in x["name"]]
    out = ["### Tracking (hybrid kinematics + CCD, Sec. 3.2)", "",
           f"Synthetic PAL sequences, 720x576, {common.counter(hyb[0], 'frames') if hyb else 0} frames each (sudden "
           "direction changes, one full occlusion, one exit from the view), kinematic prediction biased by 10-40 px; "
           f"`bench_tracking_tracker`, one OpenCV thread, {runs.context.get('num_cpus', '?')} CPUs shared with other "
           "jobs. fps = frames / wall time of `track()`; fps (CPU) = frames / thread CPU time. Rendering is not timed.",
           ""]
    out += _sequence_table(hyb) + [""]
    if hyb:
        out += _goals(hyb, g)
    if peers:
        out += _peers(peers, hyb)
    for x in runs.family("BM_Tracking_CcdFit"):
        out += [f"One CCD fit (8 px / 3 deg off, {x['name']}): {x['cpu_time']:.0f} us CPU, {x['real_time']:.0f} us "
                "wall per fit.", ""]
    if joint:
        out += ["Same run, prediction from joint readings (`SyntheticOptions::joint_space`): a 6-joint arm + the 4 "
                "EndoWrist-like joints of the needle driver and a 6-joint camera arm, posed by inverse kinematics along "
                "the same motion; the tracker gets the forward kinematics (3.3)-(3.5) of a robot description whose "
                "base-to-base transform is off by 0.4 deg and 2 mm (plus 1e-4 rad encoder noise):", ""]
        out += _sequence_table(joint) + [""]
    if data.get("rendered"):
        out += _rendered(data["rendered"], g)
    if allocs:
        out += _allocations(allocs)
    return out
