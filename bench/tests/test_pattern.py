import unittest

from onlinesurg_bench import pattern
from tests import helpers


class PatternReportTest(helpers.ReportTest):
    module = pattern

    def test_generation_rows_take_parameters_from_counters(self):
        rows = helpers.table_with(self.render(), "pattern")
        runs = [b for b in self.data["generator"]["benchmarks"] if b["name"].startswith("BM_Pattern_Generate/")]
        self.assertEqual(len(rows), len(runs))
        for r, b in zip(rows, runs):
            self.assertEqual(r["pattern"], f"{int(b['size'])}x{int(b['size'])}")
            self.assertEqual(r["d"], str(int(b["d"])))
            self.assertEqual(r["CPU ms"], f"{b['cpu_time']:.1f}")
            if (b["size"], b["d"]) == (125, 8) and b["label"] == "multi-index-hash":
                self.assertEqual(r["goal"], "≤ 10 ms: " + ("met" if b["cpu_time"] <= 10 else "not met"))

    def test_index_ratio_is_against_naive_at_the_same_radius(self):
        rows = helpers.table_with(self.render(), "query")
        index = self.data["index"]["benchmarks"]
        naive = {int(b["radius"]): b["items_per_second"] for b in index if "NaivePerPixel" in b["name"]}
        self.assertEqual(len(rows), len(index))
        for r, b in zip(rows, index):
            self.assertEqual(r["radius"], str(int(b["radius"])))
            self.assertEqual(r["× naive"], "1.0" if "Naive" in b["name"]
                             else f"{b['items_per_second'] / naive[int(b['radius'])]:.1f}")
            if b.get("label") == "multi-index-hash" and b["m"] == 0:
                self.assertEqual(r["m"], "auto")

    def test_decoder_goal_follows_the_numbers(self):
        def slow(d):
            for b in d["decoder"]["benchmarks"]:
                b["cpu_time"] += 5
        rows = helpers.table_with(self.render(helpers.modified(self.data, slow)), "index")
        goals = [r["goal"] for r in rows if r["index"].startswith("multi-index-hash")]
        self.assertTrue(goals)
        self.assertTrue(all(g == "not met" for g in goals))

    def test_largest_d_stretch_goal(self):
        text = "\n".join(self.render())
        best = max(r["check"]["min_distance"] for r in self.data["largest_d"] if r["size"] == 125 and r["check"])
        self.assertIn(f"largest checked d {best}", text)
        self.assertIn(": met." if best >= 12 else ": not met.", text)

    def test_without_cli_runs_says_not_measured(self):
        text = "\n".join(self.render(helpers.modified(self.data, lambda d: d.update(largest_d=[]))))
        self.assertIn("Not measured: no CLI binary", text)


if __name__ == "__main__":
    unittest.main()
