"""adapters_dds: streams through onlinesurg::adapters_dds between two processes, all on a loopback-only
Cyclone configuration (tests/adapters_dds/cyclonedds-loopback.xml), one case after the other:

1. PoseStamped latency at 1 kHz (bench_adapters_dds_latency ping/pong) beside Cyclone's own ddsperf
   ping/pong running at the same time (same load);
2. JointState at 1.5 kHz, reliable (bench_adapters_dds_stream pub/sub --kind joints): loss, latency,
   delivered rate;
3. stereo pairs at 60 Hz on two Image topics, sensor-data QoS (--kind stereo): 250x250 mono8 (the
   micro camera) and 640x480 bgr8 (a colour laparoscope).

ONLINESURG_DDS_BENCH_SECONDS sets each case's length (default 60 s, as the issue states its goals;
about 4 min in all)."""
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
JOINT_RATE_HZ = 1500  # the dVRK's arm rate
CAMERA_RATE_HZ = 60
# Cyclone's socket receive buffer: by default it asks for 1 MiB, less than one 640x480 bgr8 pair
# (1.8 MB), which best effort then loses in fragments when the receiver falls behind for a moment.
# This asks for 16 MiB and takes what the kernel allows (net.core.rmem_max), as ROS 2's DDS tuning
# guide advises for large messages.
LARGE_SOCKET_BUFFER = '<Internal><SocketReceiveBufferSize max="16MiB"/></Internal>'
# (case, options of bench_adapters_dds_stream, label in the report, Cyclone configuration added)
STREAMS = (
    ("joint_state", ["--kind", "joints", "--rate", str(JOINT_RATE_HZ)], "JointState, 6 joints", None),
    ("stereo_250", ["--kind", "stereo", "--rate", str(CAMERA_RATE_HZ), "--width", "250", "--height", "250",
                    "--encoding", "mono8"], "250×250 mono8", None),
    ("stereo_640", ["--kind", "stereo", "--rate", str(CAMERA_RATE_HZ), "--width", "640", "--height", "480",
                    "--encoding", "bgr8"], "640×480 bgr8", None),
    ("stereo_640_buffer", ["--kind", "stereo", "--rate", str(CAMERA_RATE_HZ), "--width", "640", "--height", "480",
                           "--encoding", "bgr8"], "640×480 bgr8, 16 MiB socket buffer", LARGE_SOCKET_BUFFER),
)
LOOPBACK = Path(__file__).resolve().parents[2] / "tests" / "adapters_dds" / "cyclonedds-loopback.xml"
# ddsperf prints one line a second per peer: "... size 12 mean 33.7us min 16.1us 50% 32.4us 90% 43.6us
# 99% 82.7us max 371.1us cnt 843" (half the round trip, as its source computes it).
_DDSPERF_LINE = re.compile(r"size (\d+) mean ([\d.]+)us min ([\d.]+)us 50% ([\d.]+)us 90% ([\d.]+)us "
                           r"99% ([\d.]+)us max ([\d.]+)us cnt (\d+)")


def _environment(extra=None):
    """The loopback configuration, and `extra` (an XML fragment Cyclone merges after it)."""
    env = dict(os.environ)
    env["CYCLONEDDS_URI"] = f"file://{LOOPBACK}" + (f",{extra}" if extra else "")
    return env


def _rmem_max():
    """The kernel's cap on a socket receive buffer (bytes), or None where it cannot be read."""
    try:
        with open("/proc/sys/net/core/rmem_max") as f:
            return int(f.read())
    except (OSError, ValueError):
        return None


def _seconds():
    return float(os.environ.get("ONLINESURG_DDS_BENCH_SECONDS", "60"))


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


def _stream(build, case, options, seconds, env):
    """One publisher and one subscriber process of bench_adapters_dds_stream: {"pub": .., "sub": ..}.

    The subscriber starts first; the publisher waits for it to match, sends its warm-up and then
    `seconds` of samples and exits; after a second for the last samples to arrive the subscriber is
    asked (SIGTERM) for what it received."""
    binary = f"{build}/bench/bench_adapters_dds_stream"
    args = [*options, "--seconds", str(seconds), "--prefix", f"/onlinesurg_bench_{os.getpid()}_{case}"]
    sub = subprocess.Popen([binary, "sub", *args], env=env, stdout=subprocess.PIPE,
                           stderr=subprocess.DEVNULL, text=True)
    try:
        pub = subprocess.run([binary, "pub", *args], env=env, stdout=subprocess.PIPE, text=True,
                             check=True, timeout=seconds + 60)
        time.sleep(1)
    finally:
        sub.send_signal(signal.SIGTERM)
        out, _ = sub.communicate(timeout=30)
    if sub.returncode != 0:
        raise RuntimeError(f"{binary} sub {' '.join(args)} failed with status {sub.returncode}")
    return {"pub": json.loads(pub.stdout), "sub": json.loads(out)}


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
    streams = {}
    for case, options, _, extra in STREAMS:
        streams[case] = {"load_average": common.load_average(),
                         **_stream(build, case, options, seconds, _environment(extra))}
    return {"seconds": seconds, "load_average": load, "cores": common.cores(), "ours": ours,
            "ddsperf": ddsperf, "streams": streams, "rmem_max": _rmem_max()}


def _median(values):
    v = sorted(values)
    return v[len(v) // 2] if v else float("nan")


def _ddsperf_summary(dp):
    secs = (dp or {}).get("seconds", [])
    return {"p50": _median([s["p50"] for s in secs]), "p99": _median([s["p99"] for s in secs]),
            "max": max((s["max"] for s in secs), default=float("nan")), "count": sum(s["cnt"] for s in secs),
            "payload": secs[0]["size"] if secs else 0}


def render(data, goals):
    """The PoseStamped section, then JointState and the stereo pairs."""
    return _render_pose(data, goals) + [""] + _render_joint_state(data, goals) + [""] + _render_stereo(data, goals)


def _render_pose(data, goals):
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
        out.append(f"- run of {data['seconds']:g} s (each case); the issue's goals are stated for 60 s, the default "
                   "(ONLINESURG_DDS_BENCH_SECONDS unset: bench/run_all.sh adapters_dds)")
    if dp["count"] == 0:
        out.append("- ddsperf (cyclonedds-tools) not found or printed no latency: no comparison")
    return out


def _stream_command(case, data):
    options = next(o for c, o, _, _ in STREAMS if c == case)
    return (f"`bench_adapters_dds_stream sub {' '.join(options)}` + `bench_adapters_dds_stream pub "
            f"{' '.join(options)} --seconds {data['seconds']:g}`")


def _lost(stream):
    """Measured samples (pairs) the publisher sent that never reached the subscriber's callback whole."""
    return max(stream["pub"]["sent"] - stream["sub"]["received"], 0)


def _render_joint_state(data, goals):
    g = goals["adapters_dds"]
    out = [f"### adapters_dds: JointState at {JOINT_RATE_HZ / 1000:g} kHz, reliable, two processes on loopback", ""]
    s = (data.get("streams") or {}).get("joint_state")
    if s is None:
        return out + ["Not measured in this run."]
    pub, sub = s["pub"], s["sub"]
    lat, lost = sub["latency_us"], _lost(s)
    out += [f"Commands: {_stream_command('joint_state', data)}, CYCLONEDDS_URI as above, after the PoseStamped case. "
            "The publisher sends a PSM's sensor_msgs/JointState (6 named joints with position, velocity and "
            "effort, as the dVRK publishes measured_js) on one topic with ROS 2's default QoS (reliable, keep "
            f"last 10) on an absolute {JOINT_RATE_HZ} Hz schedule, after 0.5 s of warm-up that is not measured. "
            "Each sample carries its sequence number (in position[0]: ROS 2 headers have none) and its publish "
            "time (header.stamp, CLOCK_MONOTONIC, read by both processes). Lost: measured samples sent that never "
            "reached the subscriber's callback; gaps: runs of consecutive lost sequence numbers; latency: publish "
            "call → the subscriber's callback, through the library's Publisher/Subscriber (checks, conversion "
            "to Eigen included); delivered rate: deliveries per second from the first to the last. "
            f"Load average at the start {' '.join(s['load_average'])}.", ""]
    rows = [["samples sent / delivered", f"{pub['sent']} / {sub['received']}"],
            ["lost (gaps, largest gap)", f"{lost} ({sub['gaps']}, {sub['largest_gap']})"],
            ["lost in the warm-up (not measured; discovery may still run)", sub["warmup_lost"]],
            ["latency p50 / p90 / p99 / max [µs]",
             f"{lat['p50']:.1f} / {lat['p90']:.1f} / {lat['p99']:.1f} / {lat['max']:.0f}"],
            ["delivered rate [Hz] (sent at)", f"{sub['delivered_rate_hz']:.1f} ({pub['send_rate_hz']:.1f})"],
            ["time between deliveries p99 / max [ms]",
             f"{sub['interarrival_ms']['p99']:.2f} / {sub['interarrival_ms']['max']:.2f}"],
            ["publish call p50 / p99 [µs]", f"{pub['publish_us']['p50']:.1f} / {pub['publish_us']['p99']:.1f}"],
            ["refused / duplicates / out of order", f"{sub['refused']} / {sub['duplicates']} / {sub['out_of_order']}"],
            ["sends > 100 µs behind the schedule", pub["late_sends"]]]
    out += common.table([f"JointState, {JOINT_RATE_HZ} Hz", "value"], rows, ["---", "---:"])
    out.append("")
    gl, gp, gr = g["joint_state_lost"], g["joint_state_p99"], g["joint_state_rate"]
    out.append(f"- lost with reliable QoS: {lost} of {pub['sent']} (goal {gl.bound()}: {gl.verdict(lost)})")
    out.append(f"- latency p99: {lat['p99']:.1f} µs (goal {gp.bound()}, one period: {gp.verdict(lat['p99'])})")
    out.append(f"- delivered rate: {sub['delivered_rate_hz']:.1f} Hz (goal {gr.bound()}: "
               f"{gr.verdict(sub['delivered_rate_hz'])})")
    return out


def _stereo_rows(cases):
    """Rows of the stereo table, one column per measured image size."""
    def ms(stats, key):
        return f"{stats[key] / 1000:.2f}"

    def col(f):
        return [f(s) for s in cases]
    return [
        ["bytes per image"] + col(lambda s: s["sub"]["width"] * s["sub"]["height"]
                                  * (1 if s["sub"]["encoding"] == "mono8" else 3)),
        ["pairs sent / delivered whole"] + col(lambda s: f"{s['pub']['sent']} / {s['sub']['received']}"),
        ["pairs lost (left, right images lost)"] + col(
            lambda s: f"{_lost(s)} ({s['sub']['lost_left']}, {s['sub']['lost_right']})"),
        ["gaps (largest gap)"] + col(lambda s: f"{s['sub']['gaps']} ({s['sub']['largest_gap']})"),
        ["delivered rate [Hz] (sent at)"] + col(
            lambda s: f"{s['sub']['delivered_rate_hz']:.2f} ({s['pub']['send_rate_hz']:.2f})"),
        ["time between pairs p99 / max [ms]"] + col(
            lambda s: f"{s['sub']['interarrival_ms']['p99']:.2f} / {s['sub']['interarrival_ms']['max']:.2f}"),
        ["pair latency p50 / p99 / max [ms]"] + col(
            lambda s: " / ".join(ms(s["sub"]["latency_us"], k) for k in ("p50", "p99", "max"))),
        ["left image latency p50 / p99 [ms]"] + col(
            lambda s: " / ".join(ms(s["sub"]["left_latency_us"], k) for k in ("p50", "p99"))),
        ["publish calls of a pair p50 / p99 [ms]"] + col(
            lambda s: " / ".join(ms(s["pub"]["publish_us"], k) for k in ("p50", "p99"))),
        ["refused / duplicates / out of order"] + col(
            lambda s: f"{s['sub']['refused']} / {s['sub']['duplicates']} / {s['sub']['out_of_order']}"),
        ["load average at the start"] + col(lambda s: " ".join(s["load_average"])),
    ]


def _mib(n):
    return "?" if n is None else f"{n / 2**20:g} MiB"


def _render_stereo(data, goals):
    g = goals["adapters_dds"]
    out = [f"### adapters_dds: stereo pairs at {CAMERA_RATE_HZ} Hz, two Image topics, sensor-data QoS", ""]
    streams = data.get("streams") or {}
    cases = [(label, streams[c]) for c, _, label, _ in STREAMS if c.startswith("stereo") and c in streams]
    if not cases:
        return out + ["Not measured in this run."]
    out += [f"Commands: {_stream_command('stereo_250', data)} (and `--width 640 --height 480 --encoding bgr8`), "
            "one size after the other, after the JointState case. The publisher sends each pair as two "
            "sensor_msgs/Image samples, left/image_raw then right/image_raw, with one stamp (as ROS 2 stereo "
            "camera drivers publish them) and the transport's default QoS for images, ROS 2's sensor data "
            f"(best effort, keep last 5), on an absolute {CAMERA_RATE_HZ} Hz schedule after 0.5 s of warm-up. "
            "250×250 mono8 is the micro stereo camera's image, 640×480 bgr8 a colour laparoscope's, measured "
            "twice: with the loopback configuration as it is (Cyclone asks for a 1 MiB socket receive buffer, "
            "less than one pair) and with `" + LARGE_SOCKET_BUFFER + "` added to CYCLONEDDS_URI (what ROS 2's "
            f"DDS tuning guide advises for large messages; the kernel caps it at net.core.rmem_max = "
            f"{_mib(data.get('rmem_max'))} here). The sequence "
            "number travels in the first 8 bytes of the pixels. A pair is delivered whole when both images reached "
            "their callbacks (the library's Subscriber<Image>, which copies the pixels into a cv::Mat); its "
            "latency runs from the publish call of the left image to the later of the two callbacks; lost "
            "pairs are those sent of which an image never arrived (best effort: no retransmission).", ""]
    out += common.table(["stereo pairs, 60 Hz"] + [label for label, _ in cases], _stereo_rows([s for _, s in cases]),
                        ["---"] + ["---:"] * len(cases))
    out.append("")
    gd, gr, gp = g["stereo_delivered"], g["stereo_rate"], g["stereo_p99"]
    for label, s in cases:
        sent = s["pub"]["sent"]
        delivered = 100.0 * s["sub"]["received"] / sent if sent else float("nan")
        rate, p99_ms = s["sub"]["delivered_rate_hz"], s["sub"]["latency_us"]["p99"] / 1000
        out.append(f"- {label}: delivered {delivered:.2f} % of the pairs (goal {gd.bound()}: {gd.verdict(delivered)}), "
                   f"at {rate:.2f} Hz (goal {gr.bound()}: {gr.verdict(rate)}), pair latency p99 {p99_ms:.2f} ms "
                   f"(goal {gp.bound()}, one frame period: {gp.verdict(p99_ms)})")
    return out
