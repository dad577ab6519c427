# etdmpc.Scenario, ClosedLoop and fly: the flight from Python is the CLI's flight.
import json
import os
import subprocess

import numpy as np
import pytest

import etdmpc

SOLVER = {"backend": "pso", "particles": 8, "iterations": 5}
OVERRIDES = ["timing.duration_s=4"]


def without_wall_times(record):
    record["summary"].pop("wall_seconds")
    record["summary"].pop("solver_seconds")
    for agent in record["agents"]:
        for step in agent["steps"]:
            step["solver"].pop("seconds")
    return record


def test_a_flown_record_equals_the_clis(tmp_path):
    scenario = etdmpc.Scenario.load("paper-example-1", set=OVERRIDES)
    assert scenario.name == "paper-example-1" and scenario.num_agents == 3
    record = etdmpc.fly(scenario, {"solver": SOLVER, "seed": 3, "threads": 2})
    out = tmp_path / "cli.json"
    subprocess.run([os.environ["ETDMPC_BINARY"], "run", "paper-example-1", "--set", OVERRIDES[0],
                    "--solver", json.dumps(SOLVER), "--seed", "3", "--out", str(out)],
                   check=True, capture_output=True)
    cli = json.loads(out.read_text())
    assert record["schema"] == cli["schema"]
    assert without_wall_times(record) == without_wall_times(cli)


def test_stepping_by_hand_gives_the_same_flight():
    scenario = etdmpc.Scenario.load("paper-example-2", set=OVERRIDES)
    options = {"solver": SOLVER, "controller": "event"}
    loop = etdmpc.ClosedLoop(scenario, options)
    assert loop.instant == 0 and not loop.done
    n = scenario.num_agents
    steps = []
    while not loop.done:
        states = loop.states
        assert states.shape == (n, 4)
        plans = loop.plans
        assert len(plans) == n and plans[0].shape == (16,)  # K = 8 controls of 2 values
        if loop.instant == 2:
            problem = loop.local_problem(0)
            assert np.isfinite(problem.cost(plans[0]))
        t = loop.time
        instant = loop.step()
        assert len(instant) == n and instant[0]["t"] == t
        steps.append(instant)
    assert len(steps) == loop.instants == 8
    record = loop.record()
    with pytest.raises(RuntimeError, match="finished"):
        loop.step()
    for i, agent in enumerate(record["agents"]):
        assert [s[i] for s in steps] == agent["steps"]
    flown = etdmpc.fly(scenario, options)
    assert without_wall_times(flown) == without_wall_times(record)


def test_bad_options_and_files_are_value_errors():
    scenario = etdmpc.Scenario.load("paper-example-1", set=OVERRIDES)
    with pytest.raises(ValueError, match="options.thread"):
        etdmpc.ClosedLoop(scenario, {"thread": 2})
    with pytest.raises(ValueError, match="controller"):
        etdmpc.fly(scenario, {"controller": "central"})
    with pytest.raises(ValueError, match="no-such-scenario"):
        etdmpc.Scenario.load("no-such-scenario")
    with pytest.raises(ValueError, match="timing.duration_s"):
        etdmpc.Scenario.load("paper-example-1", set=["timing.duration_s=-1"])
