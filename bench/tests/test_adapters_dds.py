import os
import stat
import sys
import tempfile
import textwrap
import unittest
from pathlib import Path
from unittest import mock

from onlinesurg_bench import adapters_dds
from tests import helpers


class AdaptersDdsReportTest(unittest.TestCase):
    def setUp(self):
        self.data = helpers.fixture("adapters_dds")

    def test_ddsperf_lines_are_parsed(self):
        text = ("[3020] participant vm:3019: new\n"
                "[3020] 1.001  vm:3019 size 12 mean 33.697us min 16.114us 50% 32.381us 90% 43.597us "
                "99% 82.651us max 371.102us cnt 843\n"
                "[3020] 1.001  rss:7.3MB vcsw:1755 ivcsw:103 ddsperf:5%+0% recvUC:0%+1%\n")
        rows = adapters_dds.parse_ddsperf(text)
        self.assertEqual(rows, [{"size": 12, "mean": 33.697, "min": 16.114, "p50": 32.381, "p90": 43.597,
                                 "p99": 82.651, "max": 371.102, "cnt": 843}])

    def test_ratio_is_ours_over_ddsperf_per_second_p99(self):
        lines = adapters_dds.render(self.data, helpers.goals())
        rows = helpers.table_with(lines, "latency [µs]")
        self.assertEqual(len(rows), 4)
        secs = sorted(s["p99"] for s in self.data["ddsperf"]["seconds"])
        ddsperf_p99 = secs[len(secs) // 2]
        self.assertEqual(rows[3]["p99"], f"{ddsperf_p99:.1f}")
        ratio = self.data["ours"]["half_rtt_us_per_second_median"]["p99"] / ddsperf_p99
        text = "\n".join(lines)
        self.assertIn(f"**{ratio:.2f}×**", text)
        self.assertIn("goal ≤ 1.5×: met" if ratio <= 1.5 else "goal ≤ 1.5×: not met", text)

    def test_slow_or_lossy_says_not_met(self):
        def worse(d):
            d["ours"]["half_rtt_us_per_second_median"]["p99"] = 1e6
            d["ours"]["lost"] = 3
        text = "\n".join(adapters_dds.render(helpers.modified(self.data, worse), helpers.goals()))
        self.assertIn("goal ≤ 1.5×: not met", text)
        self.assertIn("lost with reliable QoS: 3 of", text)
        self.assertIn("(goal ≤ 0 samples: not met)", text)


    def test_default_run_is_the_issues_60_s(self):
        with mock.patch.dict(os.environ, {}, clear=False):
            os.environ.pop("ONLINESURG_DDS_BENCH_SECONDS", None)
            self.assertEqual(adapters_dds._seconds(), 60.0)
        with mock.patch.dict(os.environ, {"ONLINESURG_DDS_BENCH_SECONDS": "5"}):
            self.assertEqual(adapters_dds._seconds(), 5.0)


class AdaptersDdsStreamReportTest(unittest.TestCase):
    def setUp(self):
        self.data = helpers.fixture("adapters_dds")

    def test_joint_state_table_shows_the_subscribers_numbers(self):
        lines = adapters_dds.render(self.data, helpers.goals())
        rows = {r["JointState, 1500 Hz"]: r["value"] for r in helpers.table_with(lines, "JointState, 1500 Hz")}
        s = self.data["streams"]["joint_state"]
        lat = s["sub"]["latency_us"]
        self.assertEqual(rows["latency p50 / p90 / p99 / max [µs]"],
                         f"{lat['p50']:.1f} / {lat['p90']:.1f} / {lat['p99']:.1f} / {lat['max']:.0f}")
        self.assertEqual(rows["samples sent / delivered"], f"{s['pub']['sent']} / {s['sub']['received']}")
        lost = s["pub"]["sent"] - s["sub"]["received"]
        self.assertTrue(rows["lost (gaps, largest gap)"].startswith(f"{lost} ("))

    def test_joint_state_loss_is_counted_from_what_was_sent(self):
        def lossy(d):
            sub = d["streams"]["joint_state"]["sub"]
            sub["received"] = d["streams"]["joint_state"]["pub"]["sent"] - 2
            sub["gaps"], sub["largest_gap"] = 1, 2
            sub["latency_us"]["p99"] = 900.0
        text = "\n".join(adapters_dds.render(helpers.modified(self.data, lossy), helpers.goals()))
        sent = self.data["streams"]["joint_state"]["pub"]["sent"]
        self.assertIn(f"lost with reliable QoS: 2 of {sent} (goal ≤ 0 samples: not met)", text)
        self.assertIn("latency p99: 900.0 µs (goal ≤ 667 µs, one period: not met)", text)

    def test_stereo_has_a_column_per_size_and_the_delivered_fraction(self):
        lines = adapters_dds.render(self.data, helpers.goals())
        header = next(h for h, _ in helpers.tables(lines) if h[0] == "stereo pairs, 60 Hz")
        self.assertEqual(header[1:], ["250×250 mono8", "640×480 bgr8", "640×480 bgr8, 16 MiB socket buffer"])
        rows = {r["stereo pairs, 60 Hz"]: r for r in helpers.table_with(lines, "stereo pairs, 60 Hz")}
        self.assertEqual(rows["bytes per image"]["250×250 mono8"], str(250 * 250))
        self.assertEqual(rows["bytes per image"]["640×480 bgr8"], str(640 * 480 * 3))
        s = self.data["streams"]["stereo_250"]
        fraction = 100.0 * s["sub"]["received"] / s["pub"]["sent"]
        self.assertIn(f"- 250×250 mono8: delivered {fraction:.2f} % of the pairs", "\n".join(lines))

    def test_the_larger_socket_buffer_is_added_to_the_loopback_configuration(self):
        uri = adapters_dds._environment(adapters_dds.LARGE_SOCKET_BUFFER)["CYCLONEDDS_URI"]
        self.assertEqual(uri, f"file://{adapters_dds.LOOPBACK},{adapters_dds.LARGE_SOCKET_BUFFER}")
        self.assertEqual(adapters_dds._environment()["CYCLONEDDS_URI"], f"file://{adapters_dds.LOOPBACK}")
        self.assertTrue(adapters_dds.LOOPBACK.is_file())
        text = "\n".join(adapters_dds.render(self.data, helpers.goals()))
        self.assertIn(f"net.core.rmem_max = {self.data['rmem_max'] / 2**20:g} MiB here", text)

    def test_slow_or_lossy_pairs_are_not_met(self):
        def bad(d):
            sub = d["streams"]["stereo_640"]["sub"]
            sub["received"] = d["streams"]["stereo_640"]["pub"]["sent"] // 2
            sub["delivered_rate_hz"] = 30.0
            sub["latency_us"]["p99"] = 20000.0
        text = "\n".join(adapters_dds.render(helpers.modified(self.data, bad), helpers.goals()))
        line = next(l for l in text.splitlines() if l.startswith("- 640×480 bgr8:"))
        self.assertIn("(goal ≥ 99 %: not met)", line)
        self.assertIn("at 30.00 Hz (goal ≥ 59.4 Hz: not met)", line)
        self.assertIn("p99 20.00 ms (goal ≤ 16.7 ms, one frame period: not met)", line)

    def test_data_of_a_run_without_streams_still_renders(self):
        def old(d):
            del d["streams"]
        lines = adapters_dds.render(helpers.modified(self.data, old), helpers.goals())
        self.assertEqual(lines.count("Not measured in this run."), 2)
        self.assertEqual(len(helpers.table_with(lines, "latency [µs]")), 4)


class AdaptersDdsStreamRunTest(unittest.TestCase):
    """_stream with a stand-in binary: the subscriber starts first, both get the same options, the
    subscriber is stopped by SIGTERM after the publisher exits and its JSON is what it printed then."""

    FAKE = textwrap.dedent("""\
        #!{python}
        import json, signal, sys, time
        role, args = sys.argv[1], sys.argv[2:]
        if role == "pub":
            print(json.dumps({{"sent": 7, "args": args}}))
            sys.exit(0)
        stopped = []
        signal.signal(signal.SIGTERM, lambda *_: stopped.append(1))
        end = time.time() + 20
        while not stopped and time.time() < end:
            time.sleep(0.01)
        print(json.dumps({{"received": 7, "args": args, "stopped_by_sigterm": bool(stopped)}}))
        """)

    def test_sub_then_pub_then_sigterm(self):
        with tempfile.TemporaryDirectory() as build:
            binary = Path(build) / "bench" / "bench_adapters_dds_stream"
            binary.parent.mkdir()
            binary.write_text(self.FAKE.format(python=sys.executable))
            binary.chmod(binary.stat().st_mode | stat.S_IEXEC)
            got = adapters_dds._stream(build, "joint_state", ["--kind", "joints"], 2, dict(os.environ))
        self.assertEqual(got["pub"]["sent"], 7)
        self.assertTrue(got["sub"]["stopped_by_sigterm"])
        self.assertEqual(got["pub"]["args"], got["sub"]["args"])
        self.assertEqual(got["pub"]["args"][:4], ["--kind", "joints", "--seconds", "2"])
        self.assertIn("--prefix", got["pub"]["args"])


if __name__ == "__main__":
    unittest.main()
