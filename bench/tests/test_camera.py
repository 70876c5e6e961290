import unittest

from onlinesurg_bench import camera
from tests import helpers


class CameraReportTest(unittest.TestCase):
    def setUp(self):
        self.data = helpers.fixture("camera")
        self.runs = {b["name"]: b for b in self.data["undistort"]["benchmarks"]}

    def test_one_row_per_run_with_times_and_counters(self):
        lines = camera.render(self.data, helpers.goals())
        rows = helpers.table_with(lines, "benchmark")
        self.assertEqual([r["benchmark"] for r in rows], list(self.runs))
        for r in rows:
            b = self.runs[r["benchmark"]]
            self.assertEqual(r["CPU"], f"{b['cpu_time']:.4g} {b['time_unit']}")
            self.assertEqual(r["max_err_px"], f"{b['max_err_px']:.4g}")
            self.assertNotIn("w", r)  # parameters are in the name, not repeated as columns

    def test_speedup_is_the_cpu_time_ratio_and_the_goal_is_computed(self):
        ours = self.runs["BM_Camera_UndistortNewton/w:250/h:250"]
        peer = self.runs["BM_Camera_UndistortOpenCVDefault/w:250/h:250"]
        text = "\n".join(camera.render(self.data, helpers.goals()))
        ratio = peer["cpu_time"] / ours["cpu_time"]
        self.assertIn(f"default, 250×250: **{ratio:.2f}×**", text)
        self.assertIn("goal ≥ 2×: met" if ratio >= 2 else "goal ≥ 2×: not met", text)

    def test_slower_than_the_goal_says_not_met(self):
        def slow(d):
            for b in d["undistort"]["benchmarks"]:
                if b["name"].startswith("BM_Camera_UndistortNewton"):
                    b["cpu_time"] *= 100
                    b["max_err_px"] = 1e-3
        text = "\n".join(camera.render(helpers.modified(self.data, slow), helpers.goals()))
        self.assertNotIn("goal ≥ 2×: met", text)
        self.assertEqual(text.count("goal ≥ 2×: not met"), 2)
        self.assertIn("0.001 px (goal ≤ 1e-9 px: not met)", text)


if __name__ == "__main__":
    unittest.main()
