import unittest

from onlinesurg_bench import gesture
from tests import helpers


class GestureReportTest(unittest.TestCase):
    def setUp(self):
        self.data = helpers.fixture("gesture")

    def render(self, data=None):
        return gesture.render(data or self.data, helpers.goals())

    def medians(self, prefix):
        return sorted((b for b in self.data["hmm"]["benchmarks"]
                       if b.get("aggregate_name") == "median" and b["run_name"].startswith(prefix)),
                      key=lambda b: b["run_name"])

    def test_hmm_rows_take_model_and_length_from_counters(self):
        rows = helpers.table_with(self.render(), "algorithm")
        ours = [b for algo in ("Forward", "Viterbi", "BaumWelch") for b in self.medians(f"BM_Hmm_{algo}_onlinesurg/")]
        self.assertEqual(len(rows), len(ours))
        for r, b in zip(rows, ours):
            self.assertEqual(r["T"], str(int(b["T"])))
            self.assertTrue(r["model"].startswith(b["label"]))
            peer = next((p for p in self.data["hmm"]["benchmarks"] if p.get("aggregate_name") == "median"
                         and p["run_name"] == b["run_name"].replace("_onlinesurg/", "_ghmm/")), None)
            if peer:
                self.assertEqual(r["speed-up"], f"{peer['cpu_time'] / b['cpu_time']:.2f}x")
        self.assertEqual(rows[0]["model"], "left-right 5 states x 24 symbols")

    def test_accuracy_table_and_goal_counts(self):
        rows = helpers.table_with(self.render(), "seed")
        self.assertEqual([r["seed"] for r in rows], [str(s) for s in gesture.SEEDS] + ["mean", "worst"])
        accs = [self.data["eval"][str(s)]["gesture_accuracy"] for s in gesture.SEEDS]
        text = "\n".join(self.render())
        self.assertIn(f"(met on {sum(a >= 0.95 for a in accs)} of {len(gesture.SEEDS)} seeds)", text)

    def test_poor_accuracy_is_counted(self):
        def poor(d):
            for e in d["eval"].values():
                e["gesture_accuracy"] = 0.5
        text = "\n".join(self.render(helpers.modified(self.data, poor)))
        self.assertIn(f"(met on 0 of {len(gesture.SEEDS)} seeds)", text)

    def test_slow_recognition_is_not_met(self):
        def slow(d):
            for b in d["hmm"]["benchmarks"]:
                if b["name"].startswith("BM_Gesture_Recognize/"):
                    b["cpu_time"] = 1e9 if b["time_unit"] == "ns" else 1e6
        self.assertIn("(not met)", "\n".join(self.render(helpers.modified(self.data, slow))))

    def test_absent_jigsaws_is_said(self):
        text = "\n".join(self.render(helpers.modified(self.data, lambda d: d.update(jigsaws={}))))
        self.assertIn("Skipped: data absent", text)


if __name__ == "__main__":
    unittest.main()
