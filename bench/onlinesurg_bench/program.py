"""program: the main job, guided dissection on simulated devices (bench_program_program, onlinesurg demo)."""
import os
import subprocess
import tempfile

from . import common

TITLE = "program"
_WITHOUT = "BM_Program_GuidedDissection/iterations:3"
_WITH = "BM_Program_GuidedDissectionWithDepth/iterations:2"


def _demo(cli):
    """Wall time (s) and peak RSS (MB) of the whole `onlinesurg demo` process, as a user runs it."""
    if not (os.access(cli, os.X_OK) and os.access("/usr/bin/time", os.X_OK)):
        return None
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run(["/usr/bin/time", "-f", "%e %M", "-o", f"{tmp}/time", cli, "demo", "-o",
                        f"{tmp}/demo", "-q"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                       check=True)
        with open(f"{tmp}/time") as f:
            wall, rss_kb = f.read().split()[:2]
    return {"wall_s": float(wall), "peak_rss_mb": int(rss_kb) / 1024}


def measure(build):
    return {"program": common.run_benchmark(f"{build}/bench/bench_program_program"),
            "demo": _demo(f"{build}/tools/onlinesurg")}


def render(data, goals):
    g = goals["program"]
    runs = common.Runs(data["program"])
    out = ["### program: the main job, guided dissection in closed loop on simulated devices", "",
           "Command: `bench_program_program` (program::run_simulated_dissection from start to `done`: command "
           "gesture, IBVS under the trocar constraint, depth chain, 1 kHz guided cut; the program clock is "
           "simulated, the times are wall time on this machine). The cutting tick is one `step()` of the "
           "program at the haptic rate (guide, devices, scoring), whose budget is the 1 ms period.", ""]
    rows = []
    for name, title in ((_WITHOUT, "without the depth step"), (_WITH, "with the depth step (default pattern)")):
        b = runs.get(name)
        if b is None:
            continue
        rows.append([title, f"{common.time_in(b, 's'):.2f} s", f"{b['simulated_s']:.1f} s",
                     f"{b['depth_wall_s']:.2f} s", f"{b['cut_wall_s']:.3f} s",
                     f"{b['tick_p50_us']:.1f} / {b['tick_p99_us']:.1f} / {b['tick_p999_us']:.1f} / {b['tick_max_us']:.0f}",
                     f"{b['servo_error_mm']:.3f}", f"{b['cut_rms_mm']:.4f} / {b['cut_max_mm']:.4f}"])
    out += common.table(["run", "wall", "program clock", "depth step wall", "cut wall",
                         "cut tick p50 / p99 / p99.9 / max [µs]", "servo end error [mm]", "cut RMS / max [mm]"], rows)
    out.append("")
    full = runs.get(_WITH)
    if full is not None:
        wall = common.time_in(full, "s")
        out.append(f"- whole program with every step: {wall:.2f} s wall (goal {g['program_wall'].bound()}: "
                   f"{g['program_wall'].verdict(wall)}); cut deviation {full['cut_rms_mm']:.4f} mm RMS (goal "
                   f"{g['cut_rms'].bound()}: {g['cut_rms'].verdict(full['cut_rms_mm'])}; the blade is a planar "
                   "kinematic model in this version, so this is the guide's deviation, not the arm's)")
        tick = full["tick_p999_us"]
        out.append(f"- cutting tick p99.9 {tick:.1f} µs of the 1 kHz loop's 1000 µs (goal "
                   f"{g['cut_tick_p999'].bound()}: {g['cut_tick_p999'].verdict(tick)}); depth chain "
                   f"bad > 1 px {full['depth_bad_1px_percent']:.2f} %, RMS {full['depth_rms_px']:.3f} px")
    demo = data.get("demo")
    if demo:
        out.append(f"- `onlinesurg demo` as a user runs it (component chain + the program + report.html): "
                   f"{demo['wall_s']:.2f} s wall, peak RSS {demo['peak_rss_mb']:.0f} MB")
    return out
