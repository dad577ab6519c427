# etdmpc.solve with the built-in backends, Python callables as backends, and SciPy beside the
# suite's backends in one comparison.
import json
import shutil

import numpy as np
import pytest
import scipy.optimize

import etdmpc
from conftest import LIBRARY


def slsqp(problem, x0, options):
    """scipy.optimize.minimize(method="SLSQP") as an etdmpc backend."""
    constraints = []
    if problem.num_inequalities > 0:  # SciPy's convention is fun(x) >= 0
        constraints = [{"type": "ineq", "fun": lambda x: -problem.constraints(x),
                        "jac": lambda x: -problem.jacobian(x)}]
    r = scipy.optimize.minimize(problem.cost, x0, jac=problem.gradient, method="SLSQP",
                                bounds=problem.bounds, constraints=constraints,
                                options={"maxiter": options.get("maxiter", 200), "ftol": 1e-12})
    return {"x": r.x, "status": "converged" if r.success else "failed", "message": r.message,
            "iterations": int(r.nit)}


@pytest.fixture(scope="module", autouse=True)
def scipy_backend():
    etdmpc.register_solver("scipy-slsqp", slsqp)
    yield
    etdmpc.unregister_solver("scipy-slsqp")


def test_scipy_slsqp_from_the_best_known_point_stays_there(library):
    # Each best_known is the best of several backends at large budgets: a local method started
    # there must neither leave it nor find much better (which would make best_known wrong). SLSQP
    # may give up only where the start violates a constraint (within the feasibility tolerance,
    # but not 0 as SLSQP wants it); the answer is then the best feasible point it evaluated.
    for p in library:
        best = p.best_known["cost"]
        r = etdmpc.solve(p, {"backend": "scipy-slsqp"}, start=p.best_known["x"])
        if not r["usable"]:
            assert p.max_violation(p.best_known["x"]) > 0, (p.file_name, r["message"])
        f = p.cost(r["x"])
        assert p.max_violation(r["x"]) <= 1e-6, p.file_name
        assert f <= best * (1 + 1e-9) + 1e-9, p.file_name   # never worse than its start
        assert (best - f) <= 1e-6 * abs(best), p.file_name  # and nothing much better


def test_every_builtin_backend_solves_a_library_problem():
    p = etdmpc.Fhocp.load(LIBRARY[0])
    best = p.best_known["cost"]
    names = etdmpc.solver_names()
    for spec in ({"backend": "pso", "particles": 10, "iterations": 10},
                 {"backend": "nlopt", "algorithm": "LD_SLSQP", "budget": {"evaluations": 500}},
                 {"backend": "ipopt", "budget": {"evaluations": 200}}):
        assert spec["backend"] in names
        r = etdmpc.solve(p, spec, start=p.start, seed=1)
        assert r["usable"], r
        assert r["solver"]["backend"] == spec["backend"]
        assert r["cost"] == p.cost(r["x"])
        assert r["cost"] >= best * (1 - 1e-9)
        assert r["evaluations"] > 0
    lbfgs = etdmpc.solve(p, {"backend": "nlopt", "algorithm": "LD_LBFGS",
                             "budget": {"evaluations": 2000}}, start=p.start)
    assert (lbfgs["cost"] - best) / abs(best) <= 1e-6


def test_pso_solves_are_reproducible_by_seed():
    p = etdmpc.Fhocp.load(LIBRARY[0])
    spec = json.dumps({"backend": "pso", "particles": 8, "iterations": 5})
    a, b = (etdmpc.solve(p, spec, seed=11) for _ in range(2))
    assert list(a["x"]) == list(b["x"]) and a["cost"] == b["cost"]
    c = etdmpc.solve(p, spec, seed=12)
    assert list(c["x"]) != list(a["x"])


def test_a_python_backend_is_held_to_its_budget():
    p = etdmpc.Fhocp.load(LIBRARY[0])
    seen = {}

    def random_search(problem, x0, options):
        rng = np.random.default_rng(options["seed"])
        seen.update(options)
        while True:  # until the budget stops it
            problem.cost(problem.lower + (problem.upper - problem.lower) * rng.random(problem.dimension))

    etdmpc.register_solver("random-search", random_search)
    try:
        r = etdmpc.solve(p, {"backend": "random-search", "budget": {"evaluations": 50}, "note": 3},
                         seed=5, trace=True)
    finally:
        etdmpc.unregister_solver("random-search")
    assert r["status"] == "max_evaluations"
    assert r["evaluations"] == 50
    assert seen["budget"]["evaluations"] == 50 and seen["note"] == 3 and seen["seed"] == 5
    assert r["trace"] and r["trace"][-1][2] == r["cost"]  # the best point seen is the answer
    assert r["cost"] == min(t[2] for t in r["trace"])


def test_a_failing_python_backend_is_a_failed_solve_and_a_stale_view_refuses():
    p = etdmpc.Fhocp.load(LIBRARY[0])
    kept = []

    def broken(problem, x0, options):
        kept.append(problem)
        raise ZeroDivisionError("no luck")

    etdmpc.register_solver("broken", broken)
    try:
        r = etdmpc.solve(p, {"backend": "broken"})
    finally:
        etdmpc.unregister_solver("broken")
    assert r["status"] == "failed" and "no luck" in r["message"]
    with pytest.raises(RuntimeError, match="no longer"):
        kept[0].cost(p.start)


def test_unknown_backends_and_bad_specs_are_value_errors():
    p = etdmpc.Fhocp.load(LIBRARY[0])
    with pytest.raises(ValueError, match="did you mean"):
        etdmpc.solve(p, {"backend": "nlop"})
    with pytest.raises(ValueError, match="particles"):
        etdmpc.solve(p, {"backend": "pso", "particles": -1})


def test_scipy_ranks_beside_the_suites_backends_in_compare(tmp_path):
    problems = tmp_path / "problems"
    problems.mkdir()
    chosen = [f for f in LIBRARY if "k160" in f or "clearance" in f][:4]
    for f in chosen:
        shutil.copy(f, problems)
    spec = {
        "schema": "etdmpc.compare/1", "name": "python-backends",
        "problems": "problems", "seeds": [1], "budget": {"evaluations": 2000},
        "backends": [
            {"label": "pso", "solver": {"backend": "pso", "particles": 20, "iterations": 50}},
            {"label": "nlopt-lbfgs", "solver": {"backend": "nlopt", "algorithm": "LD_LBFGS"}},
            {"label": "ipopt", "solver": {"backend": "ipopt"}},
            {"label": "scipy-slsqp", "solver": {"backend": "scipy-slsqp"}},
        ],
    }
    (tmp_path / "spec.json").write_text(json.dumps(spec))
    result = etdmpc.compare(str(tmp_path / "spec.json"), progress=False)
    # The same spec as a dict, its paths relative to the working folder.
    spec["problems"] = str(problems)
    spec["backends"] = spec["backends"][1:2]
    from_dict = etdmpc.compare(spec, progress=False)
    assert [b["label"] for b in from_dict["backends"]] == ["nlopt-lbfgs"]
    assert from_dict["backends"][0]["summary"]["success_rate"] == \
        result["backends"][1]["summary"]["success_rate"]
    table = etdmpc.compare_tables(result)
    print(table)
    for label in ("pso", "nlopt-lbfgs", "ipopt", "scipy-slsqp"):
        assert label in table
    labels = [b["label"] for b in result["backends"]]
    assert labels == ["pso", "nlopt-lbfgs", "ipopt", "scipy-slsqp"]
