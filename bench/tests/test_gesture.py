import unittest

from onlinesurg_bench import gesture
from tests import helpers


class GestureReportTest(helpers.ReportTest):
    module = gesture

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


class GestureSpottingReportTest(unittest.TestCase):
    """The spotting rows take their bounds and verdicts from goals.json."""

    COUNTERS = {"study_detection_rate": 0.96, "study_detected": 48, "study_commands": 50,
                "study_false_per_hour": 1.5, "study_false_alarms": 3, "study_manipulation_h": 2.0,
                "study_mean_delay_s": 0.2, "study_max_delay_s": 0.4, "per_line": 2e-6, "flat_states": 40}

    def rows(self, goals):
        data = helpers.fixture("gesture")
        data["spotting"] = {"benchmarks": [dict(self.COUNTERS, name="BM_Gesture_SpotStream",
                                                run_name="BM_Gesture_SpotStream", aggregate_name="median")]}
        return {r["measure"]: r for r in helpers.table_with(gesture.render(data, goals), "measure")}

    def test_verdicts_follow_the_goals(self):
        goals = helpers.goals()
        rows = self.rows(goals)
        self.assertEqual(rows["commands detected within 0.5 s of their end"]["verdict"], "met")
        self.assertEqual(rows["commands detected within 0.5 s of their end"]["goal"], "≥ 95 %")
        self.assertEqual(rows["false commands per hour of manipulation"]["verdict"], "not met")  # 1.5 > 1
        self.assertEqual(rows["detection delay, mean / max"]["verdict"], "met")
        goals["gesture"]["spotting_delay"].value = 0.3  # 0.4 s no longer meets it
        self.assertEqual(self.rows(goals)["detection delay, mean / max"]["verdict"], "not met")
