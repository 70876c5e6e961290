import unittest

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


if __name__ == "__main__":
    unittest.main()
