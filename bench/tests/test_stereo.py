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

    def test_scale_rows_name_the_bp_path_and_show_both_pipelines_peak_memory(self):
        def add_scale(d):
            common = {"run_type": "iteration", "time_unit": "ms", "sys_pct": 1.5, "fps": 5.0}
            d["speed"]["benchmarks"] += [
                {**common, "name": "BM_Stereo_Scale_Pipeline/w:640/h:480/L:128/threads:1/process_time/real_time",
                 "cpu_time": 120.0, "real_time": 121.0, "peak_MB": 95.0, "label": "pruned"},
                {**common, "name": "BM_Stereo_Scale_PipelineFullBP/w:640/h:480/L:128/threads:1/process_time/real_time",
                 "cpu_time": 490.0, "real_time": 491.0, "peak_MB": 553.0, "label": "full"},
                {**common, "name": "BM_Stereo_Scale_OpenCVSGBM_3WAY/w:640/h:480/L:128/threads:1/process_time/real_time",
                 "cpu_time": 65.0, "real_time": 65.0, "peak_MB": 600.0}]
        rows = helpers.table_with(self.render(helpers.modified(self.data, add_scale)), "method")
        self.assertEqual([r["method"] for r in rows], ["Pipeline (pruned)", "PipelineFullBP (full)", "OpenCVSGBM_3WAY"])
        self.assertEqual([r["peak RSS MB"] for r in rows], ["95", "553", "-"])
        self.assertEqual([r["CPU ms/frame"] for r in rows], ["120.0", "490.0", "65.0"])
        self.assertEqual(rows[0]["size"], "640x480x128")


if __name__ == "__main__":
    unittest.main()
