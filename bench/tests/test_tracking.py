import unittest

from onlinesurg_bench import tracking
from tests import helpers


class TrackingReportTest(unittest.TestCase):
    def setUp(self):
        self.data = helpers.fixture("tracking")

    def render(self, data=None):
        return tracking.render(data or self.data, helpers.goals())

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

    def test_allocation_table(self):
        rows = helpers.table_with(self.render(), "prediction")
        self.assertEqual(len(rows), len(self.data["allocation"]["benchmarks"]))


if __name__ == "__main__":
    unittest.main()
