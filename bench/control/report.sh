#!/usr/bin/env bash
# Usage: bench/control/report.sh BUILD_DIR
# Runs the control benchmarks and prints the Markdown section of bench/RESULTS.md (numbers from this run only).
set -euo pipefail
build="${1:?usage: report.sh BUILD_DIR}"
bin="$build/bench/bench_control_control"
[[ -x "$bin" ]] || { echo "missing $bin (build the release preset with benchmarks)" >&2; exit 2; }
json="$(mktemp)"
trap 'rm -f "$json"' EXIT
"$bin" --benchmark_format=json --benchmark_min_time=0.2 >"$json" 2>/dev/null
python3 - "$json" <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))["benchmarks"]
by = {r["name"]: r for r in runs}
def t(name, unit="us"):
    r = by[name]; f = {"ns": 1.0, "us": 1e3, "ms": 1e6}[unit]
    scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[r["time_unit"]]
    return r["real_time"] * scale / f
print("### control (haptic guidance, visual servoing, gaze, hand-eye)\n")
print("Measured by `bench/control/report.sh` (bench_control_control, this run).\n")
print("| unit | measured | goal |")
print("|---|---|---|")
h = t("BM_Control_HapticStep", "us")
print(f"| haptic step (predict + law + forces), allocation free | {h:.3f} µs | ≤ 2 µs ({'met' if h <= 2 else 'NOT met'}) |")
hl = by["BM_Control_HapticStepLatency/iterations:1"]
p9999 = hl["p9999_ns"] / 1e3
print(f"| haptic step tail latency over {int(hl['steps']):,} steps (steady clock per step, incl. a {hl['clock_ns']:.0f} ns clock read): "
      f"p50 / p99 / **p99.99** / max | {hl['p50_ns']/1e3:.3f} / {hl['p99_ns']/1e3:.3f} / **{p9999:.3f}** / {hl['max_ns']/1e3:.1f} µs | "
      f"p99.99 < 1000 µs period of the 1 kHz loop ({'met' if p9999 < 1000 else 'NOT met'}) |")
g = t("BM_Control_CutSim10s/0", "ms"); m = t("BM_Control_CutSim10s/1", "ms")
print(f"| 10 s of 1 kHz guided-cut simulation | {g:.1f} ms | < 100 ms ({'met' if g < 100 else 'NOT met'}) |")
print(f"| 10 s of 1 kHz manual-cut simulation | {m:.1f} ms | |")
s = t("BM_Control_InstrumentServoStep", "us")
print(f"| stereo IBVS step (4.20) + trocar (4.18) | {s:.3f} µs | |")
print()
print("Fig. 4.11 sinusoid (amplitude 7 mm, structure 1.5 mm), 30 s, after the 15 mm approach, same run:\n")
print("| mode | lateral RMS [mm] | lateral RMS [px] | blade angle RMS [deg] | max force [N] |")
print("|---|---|---|---|---|")
cut = lambda a: by[f"BM_Control_CutAccuracy/{a}/iterations:1"]
for arg, name in ((0, "guided (path from the truth)"), (2, "guided, path re-extracted from the micro-camera image each frame"),
                  (3, "guided, blade held between frames (no Kalman)"), (1, "manual")):
    r = cut(arg)
    print(f"| {name} | {r['lateral_rms_mm']:.4f} | {r['lateral_rms_px']:.2f} | {r['angle_rms_deg']:.3f} | {r['max_force_N']:.2f} |")
gr = cut(0); mr = cut(1); ir = cut(2); hr = cut(3)
print(f"\nGuided vs manual: lateral RMS ×{mr['lateral_rms_mm']/max(gr['lateral_rms_mm'],1e-12):.0f} smaller, "
      f"angle RMS ×{mr['angle_rms_deg']/max(gr['angle_rms_deg'],1e-12):.0f} smaller "
      f"(goals ≤ 0.05 mm: {'met' if gr['lateral_rms_mm'] <= 0.05 else 'NOT met'}, ≤ 1°: {'met' if gr['angle_rms_deg'] <= 1 else 'NOT met'}).")
print(f"Path from the image: {int(ir['image_frames'])} micro-camera frames (25 Hz, 240×320 px at 0.025 mm/px, "
      f"{int(ir['image_failures'])} without structure), extracted path vs true path {ir['path_dev_rms_px']:.3f} px RMS, "
      f"{ir['path_dev_max_px']:.2f} px max; lateral RMS ×{ir['lateral_rms_mm']/max(gr['lateral_rms_mm'],1e-12):.1f} of the path-from-truth run "
      f"(goal ≤ 0.05 mm: {'met' if ir['lateral_rms_mm'] <= 0.05 else 'NOT met'}, ≤ 1°: {'met' if ir['angle_rms_deg'] <= 1 else 'NOT met'}).")
bh = by["BM_Control_Bridge/0/iterations:1"]["rms_mm"]; bk = by["BM_Control_Bridge/1/iterations:1"]["rms_mm"]
print(f"25 frames/s → 1 kHz bridge (blade at 3 mm/s on the sine, vision noise 0.01 mm): blade estimate RMS hold {bh:.4f} mm, "
      f"Kalman {bk:.4f} mm (×{bh/bk:.1f}); in the loop the held blade gives lateral RMS ×{hr['lateral_rms_mm']/max(gr['lateral_rms_mm'],1e-12):.2f} of the predicted one.\n")
print("Gaze-contingent laparoscope alignment (A.3; 220 Hz tracker, 15 px jitter + 4 px drift, blinks; 4 fixations):\n")
print("| τ [s] | raw jitter [px] | filtered jitter [px] | reduction | white-noise bound √((2−k)/k) | max reaction (half-way) [s] | max final error [px] | aligned |")
print("|---|---|---|---|---|---|---|---|")
for tau in (100, 300, 800):
    r = by[f"BM_Control_Gaze/{tau}/iterations:1"]
    print(f"| {tau/1000:.1f} | {r['raw_jitter_px']:.2f} | {r['filtered_jitter_px']:.2f} | ×{r['jitter_reduction']:.1f} | ×{r['white_noise_reduction']:.1f} | "
          f"{r['max_reaction_s']:.3f} | {r['max_final_error_px']:.2f} | {'yes' if r['aligned'] else 'no'} |")
print()
print("Fig. 4.7 servo simulation (25 frames/s vision, 250 Hz robot, Kalman prediction):\n")
print("| task | frames to < 1 px | final error [px] | max RCM distance [mm] | wall time [ms] |")
print("|---|---|---|---|---|")
for arg, name in ((0, "instrument (stereo IBVS)"), (1, "laparoscope (L_C,v)")):
    r = by[f"BM_Control_ServoFig47/{arg}"]
    print(f"| {name} | {int(r['iterations_to_1px'])} | {r['final_error_px']:.3g} | {r['max_rcm_mm']:.2g} | {t(f'BM_Control_ServoFig47/{arg}', 'ms'):.2f} |")
print("\nHand-eye AX = XB, 15 noisy stations (σ_cam = 2 mrad / 0.3 mm, σ_robot = 0.2 mrad / 0.05 mm), time per calibration:\n")
print("| method | time [µs] | time vs Tsai |")
print("|---|---|---|")
names = ["ceres", "tsai", "park", "horaud", "andreff", "daniilidis"]
tsai = t("BM_Control_HandEye/1", "us")
for i, n in enumerate(names):
    tt = t(f"BM_Control_HandEye/{i}", "us")
    print(f"| {n} | {tt:.0f} | ×{tt/tsai:.2f} |")
levels = ["½ default (1 mrad/0.15 mm, 0.1 mrad/0.025 mm)", "default (2 mrad/0.3 mm, 0.2 mrad/0.05 mm)",
          "2× default (4 mrad/0.6 mm, 0.4 mrad/0.1 mm)", "robot ≈ camera (1 mrad/0.1 mm, 1 mrad/0.2 mm)"]
acc = lambda l: by[f"BM_Control_HandEyeAccuracy/{l}/iterations:1"]
print("\nAccuracy of X, mean over the same 150 data sets per noise level (σ camera rot/trans, robot rot/trans); "
      "Ceres = joint maximum likelihood (X, Y, true camera poses) with the true σ; cells: rotation [deg] / translation [mm]:\n")
print("| noise | " + " | ".join(names) + " | ceres / best OpenCV (rot, trans) | paired ceres − best: rot [deg], trans [mm] (± SE) |")
print("|---|" + "---|" * len(names) + "---|---|")
rot_ok = trans_ok = True
sig_levels = 0; pooled_mean = pooled_var = 0.0
for l, lname in enumerate(levels):
    r = acc(l)
    cells = [f"{r[n + '_rot_deg']:.4f} / {r[n + '_trans_mm']:.4f}" for n in names]
    br = names[int(r["best_rot"])]; bt = names[int(r["best_trans"])]
    rr = r["ceres_rot_deg"] / r[br + "_rot_deg"]; rt = r["ceres_trans_mm"] / r[bt + "_trans_mm"]
    rot_ok = rot_ok and rr <= 1; trans_ok = trans_ok and rt <= 1
    sig_levels += r["dtrans_mean_mm"] + 2 * r["dtrans_se_mm"] < 0
    pooled_mean += r["dtrans_mean_mm"]; pooled_var += r["dtrans_se_mm"] ** 2
    print(f"| {lname} | " + " | ".join(cells) + f" | ×{rr:.3f} ({br}), ×{rt:.3f} ({bt}) | "
          f"{r['drot_mean_deg']:+.4f} ± {r['drot_se_deg']:.4f}, {r['dtrans_mean_mm']:+.4f} ± {r['dtrans_se_mm']:.4f} |")
z = pooled_mean / pooled_var ** 0.5 if pooled_var > 0 else 0.0
print(f"\nGoal \"at least as accurate as the best OpenCV method\": rotation {'met' if rot_ok else 'NOT met'} at every level; "
      f"translation {'≤ ×1 at every level' if trans_ok else 'NOT ≤ ×1 at every level'} "
      f"(paired difference below −2 SE at {sig_levels} of {len(levels)} levels; summed over the independent levels "
      f"{pooled_mean:+.4f} mm, z = {z:.1f}: {'significantly better' if z < -2 else 'not significantly better'}).")
PY
