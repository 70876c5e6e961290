"""adapters_dds: PoseStamped latency through onlinesurg::adapters_dds between two processes at 1 kHz
(bench_adapters_dds_latency ping/pong) beside Cyclone's own ddsperf ping/pong in the same run, both on
a loopback-only Cyclone configuration (tests/adapters_dds/cyclonedds-loopback.xml).

ONLINESURG_DDS_BENCH_SECONDS sets each run's length (default 10 s; the issue's goal is stated for 60 s)."""
import json
import os
import re
import shutil
import signal
import subprocess
import time
from pathlib import Path

from . import common

TITLE = "adapters_dds"
RATE_HZ = 1000
LOOPBACK = Path(__file__).resolve().parents[2] / "tests" / "adapters_dds" / "cyclonedds-loopback.xml"
# ddsperf prints one line a second per peer: "... size 12 mean 33.7us min 16.1us 50% 32.4us 90% 43.6us
# 99% 82.7us max 371.1us cnt 843" (half the round trip, as its source computes it).
_DDSPERF_LINE = re.compile(r"size (\d+) mean ([\d.]+)us min ([\d.]+)us 50% ([\d.]+)us 90% ([\d.]+)us "
                           r"99% ([\d.]+)us max ([\d.]+)us cnt (\d+)")


def _environment():
    env = dict(os.environ)
    env["CYCLONEDDS_URI"] = f"file://{LOOPBACK}"
    return env


def _seconds():
    return float(os.environ.get("ONLINESURG_DDS_BENCH_SECONDS", "10"))


def _ours(build, seconds, env):
    binary = f"{build}/bench/bench_adapters_dds_latency"
    prefix = f"/onlinesurg_bench_{os.getpid()}"
    pong = subprocess.Popen([binary, "pong", "--seconds", str(seconds + 30), "--prefix", prefix],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        done = subprocess.run([binary, "ping", "--seconds", str(seconds), "--rate", str(RATE_HZ),
                               "--prefix", prefix], env=env, stdout=subprocess.PIPE, text=True, check=True)
        return json.loads(done.stdout)
    finally:
        pong.send_signal(signal.SIGTERM)
        pong.wait(timeout=10)


def parse_ddsperf(text):
    """The per-second lines of ddsperf ping's output as dicts (µs, counts)."""
    keys = ("size", "mean", "min", "p50", "p90", "p99", "max", "cnt")
    rows = []
    for m in _DDSPERF_LINE.finditer(text):
        rows.append({k: (int(v) if k in ("size", "cnt") else float(v)) for k, v in zip(keys, m.groups())})
    return rows


def _start_ddsperf(seconds, env):
    """ddsperf pong and ping 1 kHz in the background (None without ddsperf)."""
    exe = shutil.which("ddsperf")
    if exe is None:
        return None
    domain = "79"  # not the tests' (77) nor ours (78): ddsperf's topic names are fixed
    pong = subprocess.Popen([exe, "-i", domain, "-D", str(int(seconds) + 5), "pong"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(0.3)
    ping = subprocess.Popen([exe, "-i", domain, "-D", str(int(seconds) + 1), "ping", f"{RATE_HZ}Hz"],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    return pong, ping


def _finish_ddsperf(started):
    if started is None:
        return None
    pong, ping = started
    try:
        out, _ = ping.communicate(timeout=120)
    finally:
        pong.send_signal(signal.SIGTERM)
        pong.wait(timeout=10)
    rows = parse_ddsperf(out)
    return {"status": ping.returncode, "seconds": rows[1:]}  # the first second includes discovery


def measure(build):
    """Ours and ddsperf at the same time, so that both see the same load of a shared machine."""
    seconds = _seconds()
    env = _environment()
    load = common.load_average()
    started = _start_ddsperf(seconds, env)
    try:
        ours = _ours(build, seconds, env)
    finally:
        ddsperf = _finish_ddsperf(started)
    return {"seconds": seconds, "load_average": load, "cores": common.cores(), "ours": ours,
            "ddsperf": ddsperf}


def _median(values):
    v = sorted(values)
    return v[len(v) // 2] if v else float("nan")


def _ddsperf_summary(dp):
    secs = (dp or {}).get("seconds", [])
    return {"p50": _median([s["p50"] for s in secs]), "p99": _median([s["p99"] for s in secs]),
            "max": max((s["max"] for s in secs), default=float("nan")), "count": sum(s["cnt"] for s in secs),
            "payload": secs[0]["size"] if secs else 0}


def render(data, goals):
    g = goals["adapters_dds"]
    ours, dp = data["ours"], _ddsperf_summary(data["ddsperf"])
    per_second = ours["half_rtt_us_per_second_median"]
    ratio = per_second["p99"] / dp["p99"] if dp["p99"] == dp["p99"] and dp["p99"] > 0 else float("nan")
    out = ["### adapters_dds: PoseStamped latency, 1 kHz, two processes on loopback, vs ddsperf", "",
           f"Commands: `bench_adapters_dds_latency pong` + `bench_adapters_dds_latency ping --seconds "
           f"{data['seconds']:g} --rate {RATE_HZ}` (reliable, keep last 10: ROS 2's default QoS) and, "
           f"at the same time (both see the same load), `ddsperf pong` + `ddsperf ping {RATE_HZ}Hz` (its KS topic, "
           f"{dp['payload']} bytes), all with CYCLONEDDS_URI = tests/adapters_dds/cyclonedds-loopback.xml. "
           "One-way is publish → the pong's callback (CLOCK_MONOTONIC of both processes); ½ RTT is what ddsperf reports. ddsperf prints "
           "percentiles per second, so both are compared as the median over the seconds of each second's "
           f"p50 and p99. Load average at the start {' '.join(data['load_average'])} on {data['cores']} cores.",
           ""]
    rows = [["ours, one-way (publish → callback)", f"{ours['one_way_us']['p50']:.1f}",
             f"{ours['one_way_us']['p99']:.1f}", f"{ours['one_way_us']['max']:.0f}", ours["received"]],
            ["ours, ½ RTT, whole run", f"{ours['half_rtt_us']['p50']:.1f}", f"{ours['half_rtt_us']['p99']:.1f}",
             f"{ours['half_rtt_us']['max']:.0f}", ours["received"]],
            ["ours, ½ RTT, median of per-second", f"{per_second['p50']:.1f}", f"{per_second['p99']:.1f}", "", ""],
            ["ddsperf, ½ RTT, median of per-second", f"{dp['p50']:.1f}", f"{dp['p99']:.1f}",
             f"{dp['max']:.0f}", dp["count"]]]
    out += common.table(["latency [µs]", "p50", "p99", "max", "samples"], rows, ["---", "---:", "---:", "---:", "---:"])
    out.append("")
    r, lost = g["p99_vs_ddsperf"], g["lost"]
    out.append(f"- p99 ratio ours / ddsperf (½ RTT, per-second medians): **{ratio:.2f}×** (goal {r.bound()}: "
               f"{r.verdict(ratio)})")
    out.append(f"- lost with reliable QoS: {ours['lost']} of {ours['sent']} (goal {lost.bound()}: "
               f"{lost.verdict(ours['lost'])}); sends more than 100 µs behind the 1 kHz schedule: "
               f"{ours['late_sends']}")
    if data["seconds"] < 60:
        out.append(f"- run of {data['seconds']:g} s; the issue's goal is stated for 60 s "
                   "(ONLINESURG_DDS_BENCH_SECONDS=60 bench/run_all.sh adapters_dds)")
    if dp["count"] == 0:
        out.append("- ddsperf (cyclonedds-tools) not found or printed no latency: no comparison")
    return out
