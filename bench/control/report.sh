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
print("### control (haptic guidance, visual servoing, hand-eye)\n")
print("Measured by `bench/control/report.sh` (bench_control_control, this run).\n")
print("| unit | measured | goal |")
print("|---|---|---|")
h = t("BM_Control_HapticStep", "us")
print(f"| haptic step (predict + law + forces), allocation free | {h:.3f} µs | ≤ 2 µs ({'met' if h <= 2 else 'NOT met'}) |")
g = t("BM_Control_CutSim10s/0", "ms"); m = t("BM_Control_CutSim10s/1", "ms")
print(f"| 10 s of 1 kHz guided-cut simulation | {g:.1f} ms | < 100 ms ({'met' if g < 100 else 'NOT met'}) |")
print(f"| 10 s of 1 kHz manual-cut simulation | {m:.1f} ms | |")
s = t("BM_Control_InstrumentServoStep", "us")
print(f"| stereo IBVS step (4.20) + trocar (4.18) | {s:.3f} µs | |")
print()
print("Fig. 4.11 sinusoid (amplitude 7 mm, structure 1.5 mm), 30 s, after the 15 mm approach, same run:\n")
print("| mode | lateral RMS [mm] | lateral RMS [px] | blade angle RMS [deg] | max force [N] |")
print("|---|---|---|---|---|")
for arg, name in ((0, "guided"), (1, "manual")):
    r = by[f"BM_Control_CutAccuracy/{arg}/iterations:1"]
    print(f"| {name} | {r['lateral_rms_mm']:.4f} | {r['lateral_rms_px']:.2f} | {r['angle_rms_deg']:.3f} | {r['max_force_N']:.2f} |")
gr = by["BM_Control_CutAccuracy/0/iterations:1"]; mr = by["BM_Control_CutAccuracy/1/iterations:1"]
print(f"\nGuided vs manual: lateral RMS ×{mr['lateral_rms_mm']/max(gr['lateral_rms_mm'],1e-12):.0f} smaller, "
      f"angle RMS ×{mr['angle_rms_deg']/max(gr['angle_rms_deg'],1e-12):.0f} smaller "
      f"(goals ≤ 0.05 mm: {'met' if gr['lateral_rms_mm'] <= 0.05 else 'NOT met'}, ≤ 1°: {'met' if gr['angle_rms_deg'] <= 1 else 'NOT met'}).\n")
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
acc = lambda l, m: by[f"BM_Control_HandEyeAccuracy/{l}/{m}/iterations:1"]
print("\nAccuracy of X, mean over the same 60 data sets per noise level (σ camera rot/trans, robot rot/trans); "
      "Ceres = joint maximum likelihood (X, Y, true poses) with the true σ; cells: rotation [deg] / translation [mm]:\n")
print("| noise | " + " | ".join(names) + " | ceres / best OpenCV (rot, trans) |")
print("|---|" + "---|" * len(names) + "---|")
all_met = True
for l, lname in enumerate(levels):
    cells = [f"{acc(l, m)['rot_err_deg']:.4f} / {acc(l, m)['trans_err_mm']:.4f}" for m in range(6)]
    br = min(acc(l, m)["rot_err_deg"] for m in range(1, 6)); bt = min(acc(l, m)["trans_err_mm"] for m in range(1, 6))
    rr = acc(l, 0)["rot_err_deg"] / br; rt = acc(l, 0)["trans_err_mm"] / bt
    all_met = all_met and rr <= 1 and rt <= 1
    print(f"| {lname} | " + " | ".join(cells) + f" | ×{rr:.3f}, ×{rt:.3f} |")
print(f"\nGoal \"at least as accurate as the best OpenCV method\" (ratio ≤ 1 in rotation and translation at every level): "
      f"{'met' if all_met else 'NOT met'} in this run.")
PY
