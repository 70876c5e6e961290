import unittest

from onlinesurg_bench import tracking
from tests import helpers


class TrackingReportTest(helpers.ReportTest):
    module = tracking

    def hybrid(self, data=None):
        return [b for b in (data or self.data)["tracker"]["benchmarks"]
                if b["name"].startswith("BM_Tracking_HybridSequence")]

    def test_sequence_rows_by_label(self):
        rows = helpers.table_with(self.render(), "shaft colour")
        self.assertEqual([r["shaft colour"] for r in rows[:len(self.hybrid())]], [b["label"] for b in self.hybrid()])
        for r, b in zip(rows, self.hybrid()):
            self.assertEqual(r["tip mean [px]"], f"{b['tip_mean_px']:.2f}")
            self.assertEqual(r["improvement"], f"{b['improvement']:.1f}x")

    def test_goals_take_the_worst_colour(self):
        text = "\n".join(self.render())
        worst = max(b["tip_mean_px"] for b in self.hybrid())
        self.assertIn(f"worst {worst:.2f} px ({'met' if worst <= 3 else 'not met'})", text)

        def blurry(d):
            self.hybrid(d)[0]["tip_mean_px"] = 9.0
        self.assertIn("worst 9.00 px (not met)", "\n".join(self.render(helpers.modified(self.data, blurry))))

    def rendered_data(self, **changes):
        row = {"name": "BM_Tracking_Rendered/720x576/0/iterations:1/manual_time", "run_type": "iteration",
               "label": "plain", "fps_cpu": 700.0, "tip_mean_px": 3.5, "tip_p95_px": 5.5, "prediction_mean_px": 30.0,
               "improvement": 8.6, "occlusions": 2.0, "worst_recovery_frames": 3.0, "frames": 250.0,
               "real_time": 1.0, "cpu_time": 1.0, "time_unit": "ms"}
        row.update(changes)
        d = helpers.modified(self.data, lambda d: None)
        d["rendered"] = {"context": {}, "benchmarks": [row]}
        return d

    def test_rendered_goals_come_from_goals_json(self):
        g = helpers.goals()["tracking"]
        self.assertEqual(g["rendered_tip_mean"].value, 4)
        self.assertEqual(g["rendered_tip_p95"].value, 10)
        row = helpers.table_with(self.render(self.rendered_data()), "variant")[0]
        self.assertEqual(row["goals"], "met")
        self.assertEqual(row["occlusions / worst recovery [frames]"], "2 / 3")
        # Each rendered goal alone fails the row, at the bounds of goals.json.
        for key, value in [("tip_mean_px", 4.01), ("tip_p95_px", 10.5), ("improvement", 4.9),
                           ("worst_recovery_frames", 6.0), ("fps_cpu", 199.0)]:
            row = helpers.table_with(self.render(self.rendered_data(**{key: value})), "variant")[0]
            self.assertEqual(row["goals"], "not met", key)
        row = helpers.table_with(self.render(self.rendered_data(tip_mean_px=4.0, tip_p95_px=10.0)), "variant")[0]
        self.assertEqual(row["goals"], "met")

    def test_rendered_variants_missing_from_the_run_are_named(self):
        lines = self.render(self.rendered_data())
        self.assertIn("Not measured in this run (goals not met for them): specular-blur, smoke, occlusion, "
                      "crossing.", lines)

        def all_variants(d):
            row = d["rendered"]["benchmarks"][0]
            d["rendered"]["benchmarks"] = [dict(row, label=v) for v in tracking.RENDERED_VARIANTS]
        lines = self.render(helpers.modified(self.rendered_data(), all_variants))
        self.assertFalse([x for x in lines if x.startswith("Not measured")])
        rows = helpers.table_with(lines, "variant")
        self.assertEqual([r["variant"] for r in rows], tracking.RENDERED_VARIANTS)

    def test_crossing_row_reports_its_recovery(self):
        data = self.rendered_data(label="crossing", occlusions=1.0, worst_recovery_frames=2.0)
        row = helpers.table_with(self.render(data), "variant")[0]
        self.assertEqual(row["variant"], "crossing")
        self.assertEqual(row["occlusions / worst recovery [frames]"], "1 / 2")
        self.assertEqual(row["goals"], "met")
        row = helpers.table_with(self.render(self.rendered_data(label="crossing", worst_recovery_frames=7.0)),
                                 "variant")[0]
        self.assertEqual(row["goals"], "not met")

    def test_allocation_table(self):
        rows = helpers.table_with(self.render(), "prediction")
        self.assertEqual(len(rows), len(self.data["allocation"]["benchmarks"]))


if __name__ == "__main__":
    unittest.main()
