"""The controller comparison's table (envs.eval.compare) from constructed records: our means per type,
controller and state, the paper's row beside each, n/a where a controller is not run, and clear errors."""

import pytest

from envs.eval.compare import CONTROLLERS, PAPER_TABLE3, comparison_table, parse


def _rec(controller, suite, state, dr, dtheta=2.0, falls=0):
    return {"controller": controller, "suite": suite, "state": state, "speed": 0.1, "start": 0, "dr": dr,
            "dtheta": dtheta, "dr_dot": 0.1, "dtheta_dot": 0.2, "height_mean": 0.5, "height_min": 0.45,
            "falls": falls, "approach_falls": 0}


def test_table_has_our_means_and_the_paper_rows():
    recs = [_rec("policy", "linear", "standing", 0.01), _rec("policy", "linear", "standing", 0.03),
            _rec("policy", "linear", "walking", 0.05, falls=1),
            _rec("wbik", "linear", "standing", 0.02, dtheta=1.0),
            {**_rec("wbik", "linear", "standing", None), "dtheta": None, "dr_dot": None, "dtheta_dot": None,
             "falls": 1, "approach_falls": 1, "height_mean": None, "height_min": None}]
    table = comparison_table(recs, parse("policy,wbik"))
    lines = table.splitlines()
    # policy: standing mean dr (0.01 + 0.03) / 2 = 0.02; walking 0.05; 1 fall of 3 runs
    policy = next(line for line in lines if line.startswith("| Linear | whole-body policy |"))
    assert policy.split(" | ")[2:7] == ["0.0200", "2.00", "0.1000", "0.2000", "0.0500"]
    assert "| 1/3 (0) |" in policy
    paper = lines[lines.index(policy) + 1]
    assert paper.startswith("| | *paper: Multi-critic (Ours)* | *0.0095* | *1.61* |")
    # wbik: the run that fell in the approach has no errors; walking is not run
    wbik = next(line for line in lines if line.startswith("| Linear | whole-body IK"))
    assert wbik.split(" | ")[2:4] == ["0.0200", "1.00"] and wbik.count("n/a") == 4 and "| 1/2 (1) |" in wbik
    assert "*paper: Whole-body MPC* | *0.0207*" in table
    assert "Circular" not in table  # no records of that type


def test_paper_numbers_cover_every_type_controller_and_state():
    rows = {c.paper_row for c in CONTROLLERS.values()}
    for suite in ("linear", "circle", "workspace_sweep"):
        for row in rows:
            for state in ("standing", "walking"):
                assert len(PAPER_TABLE3[(suite, row, state)]) == 4
    assert PAPER_TABLE3[("workspace_sweep", "Ma [12]", "walking")] == (0.1514, 16.8287, 0.9439, 1.8366)


def test_unknown_or_no_controller_is_a_clear_error():
    with pytest.raises(ValueError, match=r"unknown controller 'decupled'; closest: \['decoupled'"):
        parse("policy,decupled")
    with pytest.raises(ValueError, match="names no controller"):
        parse(",")
    assert [c.name for c in parse("wbik,policy,wbik")] == ["wbik", "policy"]
