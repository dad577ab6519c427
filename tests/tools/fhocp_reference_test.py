#!/usr/bin/python3
"""The reference evaluator (tools/fhocp_reference.py) against `etdmpc fhocp eval`.

For every file of data/fhocp/, at its start, recorded and best_known points and at 3 seeded random
points inside the control bounds (all six in one `--x @points.json`), the two independent
implementations must agree on the cost, each of its terms, and the constraint values c(x).

Tolerance: 1e-9 relative to the cost. Where the cost is a sum of squared residuals much smaller
than the coordinates they are differences of (a formation at rest: metre-level residuals of
kilometre positions), no double-precision evaluation is that accurate: rounding the positions
by u = 2^-53 of their size moves the cost by up to u * S, S = sum_n w_n 2 |r_n| |P_n| over the
residuals r_n and coordinates P_n of the terms (the cost's condition). The rollout rounds its
positions once per sub-step, so the tolerance is max(1e-9 |f|, (nodes + 8) u S). The test prints
where that floor, not 1e-9, decided. Constraint rows agree within 1e-9 of their scale (v_max for
the airspeed rows, R + margin + |c| for the clearance rows).

A mutation check keeps the test honest: with one weight changed by 1e-6 relative the reference
must disagree with the program beyond the tolerance.

Usage: fhocp_reference_test.py ETDMPC_BINARY SOURCE_DIR
"""

import copy
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

RELATIVE = 1e-9
UNIT_ROUNDOFF = 2.0**-53
TERMS = ("formation", "centroid", "control", "penalty", "consistency", "control_rate")


def rounding_floor(reference, document, x):
    """(nodes + 8) u S: what rounding the positions alone can move the cost by (see above)."""
    problem = document["problem"]
    pos, _, _ = reference.states(problem, x)
    nodes = len(pos)
    h = problem["delta"] / problem["substeps"]
    quad = np.full(nodes, h)
    quad[0] = quad[-1] = h / 2
    w = problem["weights"]
    reference_track = np.array(problem["reference"], dtype=float)
    others = np.array(problem["others_sum"], dtype=float)
    n_agents = problem["num_agents"]
    size = lambda a: np.max(np.abs(a), axis=1)  # noqa: E731
    s = np.zeros(nodes)
    for nb in problem["neighbors"]:
        track = np.array(nb["positions"], dtype=float)
        r = np.linalg.norm(pos - track - np.array(nb["offset"], dtype=float), axis=1)
        s += 2 * w["alpha"] * r * np.maximum(size(pos), size(track))
    miss = np.linalg.norm((pos + others) / n_agents - reference_track, axis=1)
    scale = np.maximum(size(pos), np.maximum(size(others), n_agents * size(reference_track)))
    s += 2 * w["beta"] * miss * scale / n_agents
    return (nodes + 8) * UNIT_ROUNDOFF * float(np.dot(quad, s))


def points_of(document, index):
    """start, recorded, best_known and 3 random points inside the bounds, seeded by the index."""
    problem = document["problem"]
    k = problem["intervals"]
    lim = problem["limits"]
    upper = np.tile([lim["a_max"], lim["omega_max"]], k)
    rng = np.random.default_rng(1000 + index)
    randoms = [rng.uniform(-upper, upper).tolist() for _ in range(3)]
    named = [document["start"], document["recorded"]["x"], document["best_known"]["x"]]
    return ["start", "recorded", "best_known", "random 1", "random 2", "random 3"], named + randoms


def compare(reference, document, x, record):
    """(worst error relative to the cost, whether the floor decided, list of failures)."""
    ref = reference.evaluate(document, x)
    failures = []
    tolerance = max(RELATIVE * abs(ref["cost"]), rounding_floor(reference, document, x))
    worst = 0.0
    for name, mine, theirs in [("cost", ref["cost"], record["cost"])] + [
        (t, ref[t], record["cost_terms"][t]) for t in TERMS
    ]:
        error = abs(mine - theirs)
        worst = max(worst, error / abs(ref["cost"]))
        if error > tolerance:
            failures.append(
                f"{name}: reference {mine!r}, etdmpc {theirs!r}, tolerance {tolerance:.3g}"
            )
    problem = document["problem"]
    margin = problem["zone_margin"]
    for rows, scale in (("airspeed", problem["limits"]["v_max"]), ("clearance", None)):
        mine = np.array(ref[rows])
        theirs = np.array(record["inequalities"][rows])
        if mine.shape != theirs.shape:
            failures.append(f"{rows}: {mine.size} rows in the reference, {theirs.size} in etdmpc")
            continue
        if scale is None:
            # Row (n-1)*Z + z is zone z at node n.
            radii = np.array([z["radius"] for z in problem["zones"]], dtype=float)
            scale = np.tile(radii, mine.size // max(radii.size, 1)) + margin + np.abs(mine)
        bad = np.abs(mine - theirs) > RELATIVE * scale
        if np.any(bad):
            i = int(np.argmax(bad))
            failures.append(f"{rows}[{i}]: reference {mine[i]!r}, etdmpc {theirs[i]!r}")
    floor_decided = tolerance > RELATIVE * abs(ref["cost"])
    return worst, floor_decided, failures


def main():
    etdmpc, src = sys.argv[1], sys.argv[2]
    sys.path.insert(0, os.path.join(src, "tools"))
    import fhocp_reference as reference

    began = time.monotonic()
    library = os.path.join(src, "data", "fhocp")
    files = sorted(f for f in os.listdir(library) if f.endswith(".json"))
    failures, checked, worst, worst_well_conditioned, floor_points = [], 0, 0.0, 0.0, []
    mutation_caught = False
    with tempfile.TemporaryDirectory() as work:
        for index, name in enumerate(files):
            path = os.path.join(library, name)
            with open(path) as f:
                document = json.load(f)
            labels, points = points_of(document, index)
            points_file = os.path.join(work, "points.json")
            with open(points_file, "w") as f:
                json.dump(points, f)
            run = subprocess.run(
                [etdmpc, "fhocp", "eval", path, "--x", "@" + points_file],
                capture_output=True,
                text=True,
            )
            if run.returncode != 0:
                failures.append(f"{name}: etdmpc fhocp eval exit {run.returncode}: {run.stderr}")
                continue
            records = json.loads(run.stdout)
            for label, x, record in zip(labels, points, records):
                error, floor_decided, bad = compare(reference, document, x, record)
                checked += 1
                worst = max(worst, error)
                if floor_decided:
                    floor_points.append(f"{name} {label} ({error:.2g})")
                else:
                    worst_well_conditioned = max(worst_well_conditioned, error)
                failures += [f"{name} at {label}: {b}" for b in bad]
            if index == 0:
                # The mutation check: alpha changed by 1e-6 relative must be caught.
                mutated = copy.deepcopy(document)
                mutated["problem"]["weights"]["alpha"] *= 1 + 1e-6
                mutation_caught = bool(compare(reference, mutated, points[0], records[0])[2])
    if not mutation_caught:
        failures.append("mutation check: a 1e-6 change of alpha went unnoticed")
    seconds = time.monotonic() - began
    print(
        f"{len(files)} files, {checked} points in {seconds:.1f} s: largest error relative to the "
        f"cost {worst:.3g} ({worst_well_conditioned:.3g} where 1e-9 decided)"
    )
    for p in floor_points:
        print(f"  rounding floor decided: {p}")
    for f in failures:
        print(f"FAILED: {f}")
    if not files or checked != 6 * len(files):
        print(f"FAILED: expected 6 points for each of {len(files)} files, checked {checked}")
        return 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
