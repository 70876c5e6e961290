import unittest

from onlinesurg_bench import program
from tests import helpers

WITH = "BM_Program_GuidedDissectionWithDepth/iterations:2"


def run(data, name):
    return next(b for b in data["program"]["benchmarks"] if b["name"] == name)


class ProgramReportTest(unittest.TestCase):
    def setUp(self):
        self.data = helpers.fixture("program")

    def render(self, data=None):
        return "\n".join(program.render(data or self.data, helpers.goals()))

    def test_one_row_per_run_with_its_counters(self):
        rows = helpers.table_with(program.render(self.data, helpers.goals()), "run")
        self.assertEqual(len(rows), 2)
        b = run(self.data, WITH)
        self.assertEqual(rows[1]["cut RMS / max [mm]"], f"{b['cut_rms_mm']:.4f} / {b['cut_max_mm']:.4f}")
        self.assertEqual(rows[1]["program clock"], f"{b['simulated_s']:.1f} s")

    def test_goals_are_computed_from_the_run(self):
        b = run(self.data, WITH)
        wall = b["real_time"] / 1000  # ms → s
        text = self.render()
        self.assertIn(f"{wall:.2f} s wall (goal ≤ 20 s: {'met' if wall <= 20 else 'not met'})", text)
        self.assertIn(f"(goal < 1000 µs: {'met' if b['tick_p999_us'] < 1000 else 'not met'})", text)

    def test_a_slow_tick_and_a_bad_cut_are_not_met(self):
        def worse(d):
            for b in d["program"]["benchmarks"]:
                b["tick_p999_us"] = 5000.0
                b["cut_rms_mm"] = 0.5
        text = self.render(helpers.modified(self.data, worse))
        self.assertIn("(goal < 1000 µs: not met)", text)
        self.assertIn("(goal ≤ 0.05 mm: not met", text)

    def test_the_demo_line_is_left_out_without_a_measurement(self):
        data = helpers.modified(self.data, lambda d: d.update(demo=None))
        self.assertNotIn("`onlinesurg demo` as a user runs it", self.render(data))


if __name__ == "__main__":
    unittest.main()
