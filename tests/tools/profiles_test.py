#!/usr/bin/python3
"""The profile arithmetic of tools/plot_profiles.py on a 2-backend, 3-problem example worked out
by hand, and its reading of a small compare result (which runs count as failures).
Usage: profiles_test.py SOURCE_DIR"""
import json
import math
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(sys.argv.pop(1) if len(sys.argv) > 1 else ".", "tools"))
import plot_profiles as pp  # noqa: E402

INF = math.inf


class PerformanceProfile(unittest.TestCase):
    # Solve times: A = 1, 2, failed; B = 2, 1, 4. Best per problem: 1, 1, 4.
    # Ratios: A = 1, 2, inf; B = 2, 1, 1.
    costs = {"A": [1.0, 2.0, INF], "B": [2.0, 1.0, 4.0]}

    def test_ratios(self):
        r = pp.performance_ratios(self.costs)
        self.assertEqual(r["A"], [1.0, 2.0, INF])
        self.assertEqual(r["B"], [2.0, 1.0, 1.0])

    def test_profile(self):
        # tau = 1: A fastest on p1 only (1/3), B on p2 and p3 (2/3); tau = 2: A 2/3, B all;
        # tau = 1.5: as at 1; A never reaches 1 (it failed p3).
        rho = pp.performance_profile(pp.performance_ratios(self.costs), [1.0, 1.5, 2.0, 100.0])
        self.assertEqual(rho["A"], [1 / 3, 1 / 3, 2 / 3, 2 / 3])
        self.assertEqual(rho["B"], [2 / 3, 2 / 3, 1.0, 1.0])

    def test_unsolved_instance_and_zero_best(self):
        r = pp.performance_ratios({"A": [INF, 0.0], "B": [INF, 3.0]})
        self.assertEqual(r["A"], [INF, 1.0])
        self.assertEqual(r["B"], [INF, INF])


class DataProfile(unittest.TestCase):
    def test_by_hand(self):
        # Evaluations to convergence: A = 10, 30, never; B = 5, never, 45; dimensions 4, 9, 4, so
        # n + 1 = 5, 10, 5 and in simplex gradients A = 2, 3, inf; B = 1, inf, 9.
        d = pp.data_profile({"A": [10, 30, None], "B": [5, INF, 45]}, [4, 9, 4],
                            [0.5, 1, 2, 3, 9])
        self.assertEqual(d["A"], [0, 0, 1 / 3, 2 / 3, 2 / 3])
        self.assertEqual(d["B"], [0, 1 / 3, 1 / 3, 1 / 3, 2 / 3])


class ReadCompare(unittest.TestCase):
    def test_failures_are_infinite(self):
        def run(seed, gap, seconds, evaluations):
            return {"seed": seed, "gap": gap, "seconds": seconds, "evaluations": evaluations,
                    "to_target": [None], "to_convergence": [evaluations, None]}
        result = {"schema": "etdmpc.compare/1", "name": "t", "success_gap": 1e-4,
                  "targets": [1e-2], "data_profile_tolerances": [0.1, 0.001],
                  "problems": [{"name": "p", "dimension": 3}],
                  "backends": [
                      {"label": "A", "problems": [{"problem": "p", "runs": [
                          run(1, 0.0, 0.5, 100), run(2, 1e-3, 0.25, 50)]}]},
                      {"label": "B", "problems": [{"problem": "p", "runs": [
                          run(1, None, 0.1, 10), run(2, 5e-5, 1.0, 200)]}]}]}
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "c.json")
            with open(path, "w") as f:
                json.dump(result, f)
            data = pp.read_compare(path)
        a, b = data["backends"]
        # A's seed 2 misses success_gap (1e-3 > 1e-4), B's seed 1 is infeasible (gap null).
        self.assertEqual(a["seconds"], [0.5, INF])
        self.assertEqual(b["seconds"], [INF, 1.0])
        self.assertEqual(b["evaluations"], [INF, 200])
        self.assertEqual(a["tolerance"], [[100, INF], [50, INF]])
        self.assertEqual(data["dimensions"], [3, 3])


if __name__ == "__main__":
    unittest.main()
