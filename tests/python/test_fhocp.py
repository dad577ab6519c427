# etdmpc.Fhocp: the library files from Python, checked against the files' own numbers and against
# NumPy finite differences.
import os

import numpy as np
import pytest

import etdmpc
from conftest import LIBRARY, SOURCE_DIR


def test_every_library_file_evaluates_to_its_recorded_costs(library):
    for p in library:
        # The files hold their doubles exactly: the rebuilt problem gives the recorded costs.
        assert p.cost(p.recorded["x"]) == p.recorded["cost"], p.file_name
        assert p.cost(p.best_known["x"]) == p.best_known["cost"], p.file_name
        assert p.best_known["cost"] <= p.recorded["cost"]
        assert p.dimension == len(p.start) == len(p.lower) == len(p.upper)
        assert len(p.bounds) == p.dimension
        assert np.all(p.lower <= p.best_known["x"]) and np.all(p.best_known["x"] <= p.upper)


def test_cost_terms_add_up_to_the_cost(library):
    for p in library:
        terms = p.cost_terms(p.start)
        assert terms["total"] == pytest.approx(p.cost(p.start), rel=1e-12)


def test_cost_batch_is_cost_row_by_row(library):
    rng = np.random.default_rng(3)
    for p in library[:6] + library[-6:]:
        points = p.lower + (p.upper - p.lower) * rng.random((5, p.dimension))
        batch = p.cost_batch(points)
        assert batch.shape == (5,)
        assert list(batch) == [p.cost(x) for x in points]  # bit-identical, as documented


def test_gradient_matches_numpy_finite_differences(library):
    # At the warm start and at a point between it and the best known one, on every file. The
    # paper's zone penalty (28)-(29) jumps where a node crosses d_safe, so a component is compared
    # only where f is smooth across the difference: central differences with steps h and 2h agree
    # (a jump inside the wider one makes them differ by about the jump / 2h). The tolerance is
    # the truncation error, relative to the gradient's size, plus the rounding of f over h.
    h = 1e-5
    compared = skipped = 0
    for p in library:
        for x in (p.start, 0.5 * (p.start + p.best_known["x"])):
            g = p.gradient(x)
            f0 = abs(p.cost(x))
            tolerance = 1e-5 * max(np.linalg.norm(g), 1.0) + 1e-9 * f0 / h
            for k in range(p.dimension):
                e = np.zeros(p.dimension)
                e[k] = h
                narrow = (p.cost(x + e) - p.cost(x - e)) / (2 * h)
                wide = (p.cost(x + 2 * e) - p.cost(x - 2 * e)) / (4 * h)
                if abs(narrow - wide) > tolerance:
                    skipped += 1
                    assert "example-3" in p.file_name and p.zone_model == "paper-penalty", p.file_name
                    continue  # a jump of the penalty inside [x - 2h, x + 2h]
                compared += 1
                assert abs(g[k] - narrow) <= tolerance, (p.file_name, k, g[k], narrow)
    # Only the penalty's jumps are skipped (asserted above), and they are rare.
    assert skipped <= 0.05 * (compared + skipped), (compared, skipped)


def test_constraint_jacobian_matches_finite_differences(library):
    constrained = [p for p in library if p.num_inequalities > 0]
    assert constrained, "the library has clearance-constraint problems"
    for p in constrained:
        x = p.best_known["x"]
        c = p.constraints(x)
        assert c.shape == (p.num_inequalities,)
        assert p.max_violation(x) == pytest.approx(max(0.0, c.max()), abs=0.0)
        j = p.jacobian(x)
        assert j.shape == (p.num_inequalities, p.dimension)
        for k in range(p.dimension):
            e = np.zeros(p.dimension)
            e[k] = 1e-6
            column = (p.constraints(x + e) - p.constraints(x - e)) / 2e-6
            assert np.allclose(j[:, k], column, rtol=1e-4, atol=1e-6), (p.file_name, k)


def test_a_bare_name_is_a_library_file():
    name = "paper-example-1-distributed-a1-k160"
    p = etdmpc.Fhocp.load(name)
    full = etdmpc.Fhocp.load(os.path.join(SOURCE_DIR, "data", "fhocp", name + ".json"))
    assert p.file_name == full.file_name == name
    assert p.best_known["cost"] == full.best_known["cost"]


def test_bad_points_and_files_raise_value_errors(tmp_path):
    p = etdmpc.Fhocp.load(LIBRARY[0])
    with pytest.raises(ValueError, match="variables"):
        p.cost(np.zeros(p.dimension + 1))
    with pytest.raises(ValueError, match=r"one point per row"):
        p.cost_batch(np.zeros((2, p.dimension - 1)))
    bad = tmp_path / "bad.json"
    bad.write_text('{"schema": "etdmpc.fhocp/1"}')
    with pytest.raises(ValueError, match="bad.json"):
        etdmpc.Fhocp.load(str(bad))
