"""control: haptic guidance, visual servoing, gaze and hand-eye (bench_control_control)."""
from . import common

TITLE = "control"
FLAGS = ["--benchmark_min_time=0.2"]
# Row titles of the Fig. 4.11 table, by the label bench_control_control gives each cut run.
CUT_MODES = (("guided", "guided (path from the truth)"),
             ("guided, image path", "guided, path re-extracted from the micro-camera image each frame"),
             ("guided, hold", "guided, blade held between frames (no Kalman)"),
             ("manual", "manual"))
SERVO_TASKS = (("instrument", "instrument (stereo IBVS)"), ("camera", "laparoscope (L_C,v)"))
HAND_EYE_METHODS = ["ceres", "tsai", "park", "horaud", "andreff", "daniilidis"]
# The noise levels of BM_Control_HandEyeAccuracy/0..3 (kHandEyeNoise in control_bench.cpp).
HAND_EYE_LEVELS = ["½ default (1 mrad/0.15 mm, 0.1 mrad/0.025 mm)", "default (2 mrad/0.3 mm, 0.2 mrad/0.05 mm)",
                   "2× default (4 mrad/0.6 mm, 0.4 mrad/0.1 mm)", "robot ≈ camera (1 mrad/0.1 mm, 1 mrad/0.2 mm)"]


def measure(build):
    return {"control": common.run_benchmark(f"{build}/bench/bench_control_control", *FLAGS)}


def _by_label(runs, family):
    return {b.get("label", ""): b for b in runs.family(family)}


def _ratio(a, b):
    return a / max(b, 1e-12)


def _speed_rows(runs, g):
    t = common.time_in
    h = t(runs["BM_Control_HapticStep"], "us")
    hl = runs["BM_Control_HapticStepLatency/iterations:1"]
    p9999 = hl["p9999_ns"] / 1e3
    cuts = _by_label(runs, "BM_Control_CutSim10s/")
    guided, manual = t(cuts["guided"], "ms"), t(cuts["manual"], "ms")
    s = t(runs["BM_Control_InstrumentServoStep"], "us")
    goal_cell = lambda goal, v: f"{goal.bound()} ({goal.verdict(v)})"
    return common.table(["unit", "measured", "goal"], [
        ["haptic step (predict + law + forces), allocation free", f"{h:.3f} µs", goal_cell(g["haptic_step"], h)],
        [f"haptic step tail latency over {common.counter(hl, 'steps'):,} steps (steady clock per step, incl. a "
         f"{hl['clock_ns']:.0f} ns clock read): p50 / p99 / **p99.99** / max",
         f"{hl['p50_ns']/1e3:.3f} / {hl['p99_ns']/1e3:.3f} / **{p9999:.3f}** / {hl['max_ns']/1e3:.1f} µs",
         f"p99.99 {g['haptic_tail_p9999'].bound()} period of the 1 kHz loop ({g['haptic_tail_p9999'].verdict(p9999)})"],
        ["10 s of 1 kHz guided-cut simulation", f"{guided:.1f} ms", goal_cell(g["guided_cut_10s"], guided)],
        ["10 s of 1 kHz manual-cut simulation", f"{manual:.1f} ms", ""],
        ["stereo IBVS step (4.20) + trocar (4.18)", f"{s:.3f} µs", ""]])


def _cut_section(runs, g):
    cut = _by_label(runs, "BM_Control_CutAccuracy/")
    out = ["Fig. 4.11 sinusoid (amplitude 7 mm, structure 1.5 mm), 30 s, after the 15 mm approach, same run:", ""]
    out += common.table(["mode", "lateral RMS [mm]", "lateral RMS [px]", "blade angle RMS [deg]", "max force [N]"],
                        [[name, f"{cut[l]['lateral_rms_mm']:.4f}", f"{cut[l]['lateral_rms_px']:.2f}",
                          f"{cut[l]['angle_rms_deg']:.3f}", f"{cut[l]['max_force_N']:.2f}"] for l, name in CUT_MODES])
    gr, mr, ir, hr = cut["guided"], cut["manual"], cut["guided, image path"], cut["guided, hold"]
    lat, ang = g["cut_lateral_rms"], g["cut_angle_rms"]
    verdicts = lambda r: (f"goals {lat.bound()}: {lat.verdict(r['lateral_rms_mm'])}, "
                          f"{ang.bound()}: {ang.verdict(r['angle_rms_deg'])}")
    bridge = _by_label(runs, "BM_Control_Bridge/")
    bh, bk = bridge["hold"]["rms_mm"], bridge["kalman"]["rms_mm"]
    out += ["", f"Guided vs manual: lateral RMS ×{_ratio(mr['lateral_rms_mm'], gr['lateral_rms_mm']):.0f} smaller, "
            f"angle RMS ×{_ratio(mr['angle_rms_deg'], gr['angle_rms_deg']):.0f} smaller (guided: {verdicts(gr)}).",
            f"Path from the image: {common.counter(ir, 'image_frames')} micro-camera frames (25 Hz, 240×320 px at "
            f"0.025 mm/px, {common.counter(ir, 'image_failures')} without structure), extracted path vs true path "
            f"{ir['path_dev_rms_px']:.3f} px RMS, {ir['path_dev_max_px']:.2f} px max; lateral RMS "
            f"×{_ratio(ir['lateral_rms_mm'], gr['lateral_rms_mm']):.1f} of the path-from-truth run ({verdicts(ir)}).",
            f"25 frames/s → 1 kHz bridge (blade at 3 mm/s on the sine, vision noise 0.01 mm): blade estimate RMS hold "
            f"{bh:.4f} mm, Kalman {bk:.4f} mm (×{bh/bk:.1f}); in the loop the held blade gives lateral RMS "
            f"×{_ratio(hr['lateral_rms_mm'], gr['lateral_rms_mm']):.2f} of the predicted one.", ""]
    return out


def _gaze_section(runs):
    out = ["Gaze-contingent laparoscope alignment (A.3; 220 Hz tracker, 15 px jitter + 4 px drift, blinks; "
           "4 fixations):", ""]
    rows = [[f"{r['tau_s']:.1f}", f"{r['raw_jitter_px']:.2f}", f"{r['filtered_jitter_px']:.2f}",
             f"×{r['jitter_reduction']:.1f}", f"×{r['white_noise_reduction']:.1f}", f"{r['max_reaction_s']:.3f}",
             f"{r['max_final_error_px']:.2f}", "yes" if r["aligned"] else "no"] for r in runs.family("BM_Control_Gaze/")]
    out += common.table(["τ [s]", "raw jitter [px]", "filtered jitter [px]", "reduction",
                         "white-noise bound √((2−k)/k)", "max reaction (half-way) [s]", "max final error [px]",
                         "aligned"], rows)
    out += ["", "Fig. 4.7 servo simulation (25 frames/s vision, 250 Hz robot, Kalman prediction):", ""]
    servo = _by_label(runs, "BM_Control_ServoFig47/")
    out += common.table(["task", "frames to < 1 px", "final error [px]", "max RCM distance [mm]", "wall time [ms]"],
                        [[name, common.counter(servo[l], "iterations_to_1px"), f"{servo[l]['final_error_px']:.3g}",
                          f"{servo[l]['max_rcm_mm']:.2g}", f"{common.time_in(servo[l], 'ms'):.2f}"]
                         for l, name in SERVO_TASKS])
    return out


def _hand_eye_section(runs, g):
    out = ["", "Hand-eye AX = XB, 15 noisy stations (σ_cam = 2 mrad / 0.3 mm, σ_robot = 0.2 mrad / 0.05 mm), "
           "time per calibration:", ""]
    times = _by_label(runs, "BM_Control_HandEye/")
    tsai = common.time_in(times["tsai"], "us")
    out += common.table(["method", "time [µs]", "time vs Tsai"],
                        [[n, f"{common.time_in(times[n], 'us'):.0f}", f"×{common.time_in(times[n], 'us')/tsai:.2f}"]
                         for n in HAND_EYE_METHODS])
    out += ["", "Accuracy of X, mean over the same 150 data sets per noise level (σ camera rot/trans, robot "
            "rot/trans); Ceres = joint maximum likelihood (X, Y, true camera poses) with the true σ; cells: "
            "rotation [deg] / translation [mm]:", ""]
    rows, rot_ok, trans_ok, significant, pooled_mean, pooled_var = [], 0, 0, 0, 0.0, 0.0
    levels = runs.family("BM_Control_HandEyeAccuracy/")
    for lname, r in zip(HAND_EYE_LEVELS, levels):
        br, bt = HAND_EYE_METHODS[common.counter(r, "best_rot")], HAND_EYE_METHODS[common.counter(r, "best_trans")]
        rr, rt = r["ceres_rot_deg"] / r[br + "_rot_deg"], r["ceres_trans_mm"] / r[bt + "_trans_mm"]
        rot_ok += g["hand_eye_vs_best"].met(rr)
        trans_ok += g["hand_eye_vs_best"].met(rt)
        significant += r["dtrans_mean_mm"] + 2 * r["dtrans_se_mm"] < 0
        pooled_mean += r["dtrans_mean_mm"]
        pooled_var += r["dtrans_se_mm"] ** 2
        rows.append([lname, *[f"{r[n + '_rot_deg']:.4f} / {r[n + '_trans_mm']:.4f}" for n in HAND_EYE_METHODS],
                     f"×{rr:.3f} ({br}), ×{rt:.3f} ({bt})",
                     f"{r['drot_mean_deg']:+.4f} ± {r['drot_se_deg']:.4f}, "
                     f"{r['dtrans_mean_mm']:+.4f} ± {r['dtrans_se_mm']:.4f}"])
    out += common.table(["noise", *HAND_EYE_METHODS, "ceres / best OpenCV (rot, trans)",
                         "paired ceres − best: rot [deg], trans [mm] (± SE)"], rows)
    z = pooled_mean / pooled_var ** 0.5 if pooled_var > 0 else 0.0
    n = len(levels)
    out += ["", f"Goal \"at least as accurate as the best OpenCV method\" (ceres / best "
            f"{g['hand_eye_vs_best'].bound()}): rotation at {rot_ok} of {n} levels "
            f"({common.met_text(rot_ok == n)}), translation at {trans_ok} of {n} levels ({common.met_text(trans_ok == n)}) "
            f"(paired difference below −2 SE at {significant} of {len(levels)} levels; summed over the independent "
            f"levels {pooled_mean:+.4f} mm, z = {z:.1f}: "
            f"{'significantly better' if z < -2 else 'not significantly better'})."]
    return out


def render(data, goals):
    g = goals["control"]
    runs = common.Runs(data["control"])
    out = ["### control (haptic guidance, visual servoing, gaze, hand-eye)", "",
           "Measured by `python3 -m onlinesurg_bench control` (bench_control_control, this run).", ""]
    out += _speed_rows(runs, g)
    out.append("")
    return out + _cut_section(runs, g) + _gaze_section(runs) + _hand_eye_section(runs, g)
