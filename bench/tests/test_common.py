"""Unit tests of onlinesurg_bench.common: goals, verdicts, run look-up, units, tables."""
import json
import unittest

from onlinesurg_bench import COMPONENTS, common


class GoalTest(unittest.TestCase):
    def test_comparisons_decide_met(self):
        le = common.Goal("g", {"goal": 2, "unit": "µs", "comparison": "<="})
        self.assertTrue(le.met(2.0))
        self.assertFalse(le.met(2.0001))
        lt = common.Goal("g", {"goal": 1000, "unit": "µs", "comparison": "<"})
        self.assertFalse(lt.met(1000))
        ge = common.Goal("g", {"goal": 95, "unit": "%", "comparison": ">="})
        self.assertTrue(ge.met(95))
        self.assertEqual(ge.verdict(94.9), "not met")
        gt = common.Goal("g", {"goal": 1, "unit": "×", "comparison": ">"})
        self.assertEqual(gt.verdict(1.01), "met")

    def test_nan_never_meets(self):
        self.assertFalse(common.Goal("g", {"goal": 1, "comparison": "<="}).met(float("nan")))

    def test_bound_text(self):
        self.assertEqual(common.Goal("g", {"goal": 2, "unit": "µs", "comparison": "<="}).bound(), "≤ 2 µs")
        self.assertEqual(common.Goal("g", {"goal": 2, "unit": "×", "comparison": ">="}).bound(), "≥ 2×")
        self.assertEqual(common.Goal("g", {"goal": 1e-9, "unit": "px", "comparison": "<="}).bound(), "≤ 1e-9 px")
        self.assertEqual(common.Goal("g", {"goal": 12, "unit": "", "comparison": ">="}).bound(), "≥ 12")
        self.assertEqual(common.Goal("g", {"goal": 95, "unit": "%", "comparison": ">="}).bound(), "≥ 95 %")

    def test_unknown_comparison_is_refused(self):
        with self.assertRaises(ValueError):
            common.Goal("g", {"goal": 1, "comparison": "=="})

    def test_goals_file_has_every_component(self):
        goals = common.load_goals()
        self.assertEqual(set(goals), set(COMPONENTS))
        with open(common.GOALS_FILE) as f:
            raw = json.load(f)
        for component, entries in raw.items():
            if component.startswith("_"):
                continue
            for name, spec in entries.items():
                self.assertIn("goal", spec, f"{component}.{name}")
                self.assertIn("unit", spec, f"{component}.{name}")
                self.assertIn(spec["comparison"], ("<=", "<", ">=", ">"), f"{component}.{name}")


class RunsTest(unittest.TestCase):
    DATA = {"context": {"num_cpus": 2}, "benchmarks": [
        {"name": "BM_A/1", "run_name": "BM_A/1", "run_type": "iteration", "real_time": 2.0, "cpu_time": 1.0,
         "time_unit": "ms"},
        {"name": "BM_A/1_mean", "run_name": "BM_A/1", "run_type": "aggregate", "aggregate_name": "mean",
         "real_time": 3.0, "cpu_time": 1.5, "time_unit": "ms"},
        {"name": "BM_A/1_median", "run_name": "BM_A/1", "run_type": "aggregate", "aggregate_name": "median",
         "real_time": 4.0, "cpu_time": 2.0, "time_unit": "ms"},
        {"name": "BM_B", "run_name": "BM_B", "run_type": "iteration", "error_occurred": True,
         "error_message": "no data", "real_time": 0, "cpu_time": 0, "time_unit": "ns"}]}

    def test_iterations_and_aggregates_are_kept_apart(self):
        self.assertEqual([b["name"] for b in common.Runs(self.DATA).rows], ["BM_A/1", "BM_B"])
        median = common.Runs(self.DATA, aggregate="median")
        self.assertEqual(median["BM_A/1"]["real_time"], 4.0)
        self.assertEqual(len(median.rows), 1)

    def test_errors_and_families(self):
        runs = common.Runs(self.DATA, skip_errors=True)
        self.assertEqual([b["name"] for b in runs.family("BM_")], ["BM_A/1"])
        self.assertEqual([b["name"] for b in runs.errors()], ["BM_B"])
        self.assertEqual(runs.context["num_cpus"], 2)


class FormatTest(unittest.TestCase):
    def test_time_units(self):
        b = {"real_time": 1500.0, "cpu_time": 750.0, "time_unit": "us"}
        self.assertAlmostEqual(common.time_in(b, "ms"), 1.5)
        self.assertAlmostEqual(common.time_in(b, "ns", "cpu_time"), 750e3)
        self.assertAlmostEqual(common.time_in({"real_time": 2.0, "time_unit": "s"}, "ms"), 2000.0)

    def test_table(self):
        self.assertEqual(common.table(["a", "b"], [[1, "x"]], ["---", "---:"]),
                         ["| a | b |", "|---|---:|", "| 1 | x |"])

    def test_counter_rounds(self):
        self.assertEqual(common.counter({"n": 6.999999999}, "n"), 7)


if __name__ == "__main__":
    unittest.main()
