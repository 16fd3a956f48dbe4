"""The issue-21 targets table from constructed records: means, worst groups and ratios worked out by hand."""

import pytest

from envs.eval.targets import Evidence, target_rows, targets_table


def rec(suite, state, name=None, start=0, dr=0.01, dtheta=1.0, falls=0, height=0.53, vel=0.05, perturbation="none"):
    return {"suite": suite, "state": state, "name": name or f"{suite}_{state}", "start": start, "dr": dr,
            "dtheta": dtheta, "falls": falls, "height_mean": height, "vel_error": vel, "perturbation": perturbation}


def rows_by_name(ev):
    return {r.name: r for r in target_rows(ev)}


def test_tracking_rows_are_means_and_worst_groups():
    recs = [rec("linear", "walking", dr=0.03, dtheta=5.0, vel=0.06), rec("linear", "walking", start=1, dr=0.05,
                                                                         dtheta=7.0, vel=0.12),
            rec("linear", "standing", dr=0.03, dtheta=2.0, height=0.45),
            rec("rotation", "standing", name="rotation_x", dtheta=4.0),
            rec("rotation", "standing", name="rotation_y", dtheta=12.0),
            *[rec("semicircle", "standing", start=k, dr=0.05, falls=int(k == 0)) for k in range(64)]]
    rows = rows_by_name(Evidence(recs=recs, nominal_height=0.538))
    walk = rows["walking, linear dr / dtheta"]
    assert walk.measured == "0.0400 / 6.00" and walk.met  # (0.03 + 0.05) / 2 = 0.04 <= 0.04; 6 deg <= 10
    assert rows["standing, linear dr / dtheta"].met is False  # 0.03 m > 0.02 m
    assert rows["standing, semicircle (r 0.6 m) dr"].met  # 0.05 <= 0.08 (a fall's record still has its dr)
    rot = rows["pure EE rotations (+-45 deg about each task axis), worst run"]
    assert rot.measured == "12.00 (rotation_y)" and rot.met is False
    assert rows["base velocity tracking while walking"].measured == "0.090" and rows[
        "base velocity tracking while walking"].met is False  # (0.06 + 0.12) / 2
    height = rows["torso height while tracking (worst suite)"]
    assert height.measured.startswith("0.450 m (-0.088; linear standing)") and height.met is False
    falls = rows["falls, every suite (worst suite)"]
    assert falls.measured == "1/64 (semicircle standing); 1/69 in all" and falls.met is False  # 1.6 % > 1 %
    assert rows["walking, circle dr"].met is None and rows["walking, circle dr"].measured == "-"


def test_robustness_deploy_and_student_rows():
    teacher = [rec("linear", "standing", dr=0.02, dtheta=2.0), rec("circle", "standing", dr=0.04, dtheta=4.0)]
    robust = [rec("linear", "standing", dr=0.02), rec("linear", "standing", dr=0.029, perturbation="latency=1"),
              *[rec("linear", "standing", start=k, perturbation="push=0.5,every=3", falls=int(k == 0))
                for k in range(32)]]
    deploy = {"400 Hz newton": [rec("linear", "standing", dr=0.02, dtheta=2.0)],
              "1000 Hz newton": [rec("linear", "standing", dr=0.023, dtheta=2.6)]}
    student = [rec("linear", "standing", dr=0.024, dtheta=2.6), rec("circle", "standing", dr=0.048, dtheta=5.2),
               rec("semicircle", "standing", dr=1.0, dtheta=50.0)]  # no teacher record: not compared
    s_robust = [rec("linear", "standing", dr=0.02), rec("linear", "walking", dr=0.04),  # mean 0.03
                rec("linear", "standing", dr=0.05, perturbation="latency=1"),
                rec("linear", "walking", dr=0.034, perturbation="latency=1"),  # mean 0.042 = 1.4 x 0.03
                *[rec("linear", state, start=k, perturbation="push=0.5,every=3", falls=int(k < falls))
                  for state, falls in (("standing", 2), ("walking", 1)) for k in range(32)]]
    rows = rows_by_name(Evidence(recs=teacher, robustness=robust, sim_to_sim=deploy, student=student,
                                 student_robustness=s_robust))
    assert rows["pushes of 0.5 m/s every 3 s: falls (worst suite)"].met  # 1/32 = 3.1 % <= 5 %
    late = rows["20 ms latency (1 control step): dr / unperturbed dr"]
    assert late.measured.startswith("1.45x") and late.met
    dep = rows["torch-free deploy loop at 1 kHz vs 400 Hz: change of mean dr / dtheta"]
    assert dep.measured.startswith("+15.0% / +30.0%") and dep.met is False
    stu = rows["distilled student: dr / dtheta vs the teacher"]
    assert stu.measured == "1.20x / 1.30x" and stu.met is False  # 0.036 / 0.03; 3.9 / 3.0
    assert rows["distilled student: falls (worst suite)"].met
    s_push = rows["distilled student: pushes of 0.5 m/s every 3 s: falls (worst suite)"]
    assert s_push.measured == "2/32 (linear standing); 3/64 in all" and s_push.met is False  # 6.25 % > 5 %
    s_late = rows["distilled student: 20 ms latency (1 control step): dr / unperturbed dr"]
    assert s_late.measured == "1.40x (0.0420 / 0.0300 m)" and s_late.met
    no_student = rows_by_name(Evidence(recs=teacher, robustness=robust))
    assert no_student["distilled student: pushes of 0.5 m/s every 3 s: falls (worst suite)"].met is None


def test_the_table_counts_met_missed_and_unmeasured():
    table = targets_table(Evidence(recs=[rec("linear", "standing", dr=0.01, dtheta=1.0)], nominal_height=0.538))
    assert "| standing, linear dr / dtheta | <= 0.02 m / <= 6 deg | 0.0100 / 1.00 | 0.0095 m / 1.61 deg | yes |" in table
    assert table.strip().endswith("3 of 16 targets met, 0 missed, 13 not measured")
    assert table.startswith("**Not the protocol: 1 random start(s) per path, it needs >= 32")
    with pytest.raises(KeyError):  # records without their keys are a bug of the caller, not a silent row
        target_rows(Evidence(recs=[{"suite": "linear"}]))


def test_the_table_says_when_a_path_had_fewer_starts_than_the_protocol():
    full = [rec("linear", "standing", start=k) for k in range(32)]
    assert targets_table(Evidence(recs=full)).startswith("| | target |")
    short = full + [rec("circle", "standing", start=k) for k in range(31)]  # one path with 31 starts
    assert targets_table(Evidence(recs=short)).startswith("**Not the protocol: 31 random start(s) per path")
