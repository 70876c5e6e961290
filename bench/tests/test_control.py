import unittest

from onlinesurg_bench import control
from tests import helpers


def run(data, name):
    return next(b for b in data["control"]["benchmarks"] if b["name"] == name)


def labelled(data, family, label):
    return next(b for b in data["control"]["benchmarks"] if b["name"].startswith(family) and b.get("label") == label)


class ControlReportTest(helpers.ReportTest):
    module = control

    def test_speed_table_goals(self):
        rows = helpers.table_with(self.render(), "unit")
        self.assertEqual(len(rows), 5)
        h = run(self.data, "BM_Control_HapticStep")
        us = h["real_time"] * {"ns": 1e-3, "us": 1.0, "ms": 1e3}[h["time_unit"]]
        self.assertEqual(rows[0]["measured"], f"{us:.3f} µs")
        self.assertEqual(rows[0]["goal"], f"≤ 2 µs ({'met' if us <= 2 else 'not met'})")

    def test_slow_haptic_step_is_not_met(self):
        def slow(d):
            run(d, "BM_Control_HapticStep")["real_time"] = 5e3 if run(d, "BM_Control_HapticStep")["time_unit"] == "ns" else 5
        rows = helpers.table_with(self.render(helpers.modified(self.data, slow)), "unit")
        self.assertEqual(rows[0]["goal"], "≤ 2 µs (not met)")

    def test_cut_rows_follow_labels(self):
        rows = helpers.table_with(self.render(), "mode")
        self.assertEqual([r["mode"] for r in rows], [name for _, name in control.CUT_MODES])
        manual = labelled(self.data, "BM_Control_CutAccuracy/", "manual")
        self.assertEqual(rows[-1]["lateral RMS [mm]"], f"{manual['lateral_rms_mm']:.4f}")

    def test_gaze_tau_comes_from_the_counter(self):
        rows = helpers.table_with(self.render(), "τ [s]")
        self.assertEqual([r["τ [s]"] for r in rows], ["0.1", "0.3", "0.8"])

    def test_hand_eye_ratio_and_verdict(self):
        text = "\n".join(self.render())
        names = control.HAND_EYE_METHODS
        levels = [b for b in self.data["control"]["benchmarks"] if b["name"].startswith("BM_Control_HandEyeAccuracy/")]
        ok = sum(b["ceres_rot_deg"] / b[names[int(b["best_rot"])] + "_rot_deg"] <= 1 for b in levels)
        self.assertIn(f"rotation at {ok} of {len(levels)} levels ({'met' if ok == len(levels) else 'not met'})", text)

        def worse(d):
            for b in d["control"]["benchmarks"]:
                if b["name"].startswith("BM_Control_HandEyeAccuracy/"):
                    b["ceres_rot_deg"] = 10 * b[names[int(b["best_rot"])] + "_rot_deg"]
        self.assertIn(f"rotation at 0 of {len(levels)} levels (not met)", "\n".join(self.render(helpers.modified(self.data, worse))))


if __name__ == "__main__":
    unittest.main()
