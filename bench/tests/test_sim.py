import unittest

from onlinesurg_bench import sim
from tests import helpers


class SimReportTest(helpers.ReportTest):
    module = sim

    def test_render_table_has_every_median_run(self):
        rows = helpers.table_with(self.render(), "benchmark")
        medians = [b for b in self.data["render"]["benchmarks"] if b.get("aggregate_name") == "median"]
        self.assertEqual([r["benchmark"] for r in rows], [f"`{b['run_name']}`" for b in medians])
        for r, b in zip(rows, medians):
            single = b.get("render_threads") == 1 and b.get("rays_per_frame")
            self.assertEqual(r["rays/s per CPU s (single-threaded rows)"] != "", bool(single))

    def test_goal_verdict_uses_the_two_thread_wall_time(self):
        t2 = next(b for b in self.data["render"]["benchmarks"] if b.get("aggregate_name") == "median"
                  and b["run_name"].startswith("BM_Sim_RenderStereo/tissue/") and b.get("render_threads") == 2)
        wall = t2["real_time"] * {"ms": 1, "us": 1e-3, "ns": 1e-6, "s": 1e3}[t2["time_unit"]]
        text = "\n".join(self.render())
        self.assertIn(f"measured {wall:.1f} ms wall", text)
        self.assertIn(f"the goal: {'met' if wall <= 100 else 'not met'})", text)

    def test_decoding_rows_and_goal_count(self):
        rows = helpers.table_with(self.render(), "d_H")
        all_rows = self.data["decoding_all_phases"]["rows"]
        self.assertEqual(len(rows), len(all_rows))
        self.assertEqual([r["ours, all phases"] for r in rows], [f"**{a['cells_correct']}**" for a in all_rows])
        above = sum(1 for a in all_rows if a.get("reference") and a["cells_correct"] >= a["reference"]["decoded"])
        text = "\n".join(self.render())
        self.assertIn(f"{above} of {len(all_rows)} rows", text)
        self.assertEqual("Rows short of it" in text, above < len(all_rows))

    def test_every_row_above_reference_meets_the_goal(self):
        def lift(d):
            for a in d["decoding_all_phases"]["rows"]:
                if a.get("reference"):
                    a["cells_correct"] = max(a["cells_correct"], a["reference"]["decoded"])
        text = "\n".join(self.render(helpers.modified(self.data, lift)))
        self.assertIn("(all phases: met)", text)
        self.assertNotIn("Rows short of it", text)


if __name__ == "__main__":
    unittest.main()
