import unittest

from onlinesurg_bench import stereo
from tests import helpers


class StereoReportTest(helpers.ReportTest):
    module = stereo

    def test_speed_rows_and_ratio_to_the_peer(self):
        rows = helpers.table_with(self.render(), "benchmark (250x250, 64 labels)")
        runs = {b["name"].split("/")[0]: b for b in self.data["speed"]["benchmarks"]
                if not b.get("error_occurred") and not b["name"].startswith("BM_Stereo_BPKernel")}
        self.assertEqual([r["benchmark (250x250, 64 labels)"] for r in rows], list(runs))
        peer = runs["BM_Stereo_OpenCVSGBM_HH"]["cpu_time"]
        for r in rows:
            self.assertEqual(r["CPU time / StereoSGBM HH"],
                             f"{runs[r['benchmark (250x250, 64 labels)']]['cpu_time'] / peer:.2f}")

    def test_census_bp_goal(self):
        b = next(b for b in self.data["speed"]["benchmarks"] if b["name"].startswith("BM_Stereo_CensusBP/"))
        text = "\n".join(self.render())
        self.assertIn(f"{b['cpu_time']:.1f} ms = {1000 / b['cpu_time']:.1f} fps "
                      f"({'met' if b['cpu_time'] <= 25 else 'not met'})", text)

        def slow(d):
            next(b for b in d["speed"]["benchmarks"] if b["name"].startswith("BM_Stereo_CensusBP/"))["cpu_time"] = 40.0
        self.assertIn("40.0 ms = 25.0 fps (not met)", "\n".join(self.render(helpers.modified(self.data, slow))))

    def test_batch_memory_goal_allows_five_percent_and_two_mb(self):
        def grow(extra_kb):
            def edit(d):
                base = int(d["batch"][1][1])
                d["batch"][2][1] = str(int(base * 1.05) + extra_kb)
            return edit
        self.assertIn("MB more for 10 pairs than for 2: met", "\n".join(self.render(helpers.modified(self.data, grow(1024)))))
        self.assertIn("MB more for 10 pairs than for 2: not met",
                      "\n".join(self.render(helpers.modified(self.data, grow(4096)))))

    def test_gcp_settings_come_from_labels(self):
        rows = helpers.table_with(self.render(), "setting")
        self.assertEqual([r["setting"] for r in rows], [b["label"] for b in self.data["gcp"]["benchmarks"]])
        self.assertEqual(rows[0]["setting"], "ad_4it_smoothness_only")


if __name__ == "__main__":
    unittest.main()
