"""The walk-and-reach targets table from constructed records: means, worst groups and ratios worked out by hand."""

import pytest

from envs.eval.targets import Evidence, target_rows, targets_table


def rec(suite, state, name=None, start=0, dr=0.01, dtheta=1.0, falls=0, height=0.53, vel=0.05, perturbation="none",
        dr_dot=0.05, swing=None):
    swing = dict(zip(("LF", "LH", "RF", "RH"), swing)) if swing else None
    return {"suite": suite, "state": state, "name": name or f"{suite}_{state}", "start": start, "dr": dr,
            "dtheta": dtheta, "falls": falls, "height_mean": height, "vel_error": vel, "perturbation": perturbation,
            "dr_dot": dr_dot, "swing_ratio": swing}


def rows_by_name(ev):
    return {r.name: r for r in target_rows(ev)}


def test_tracking_rows_are_means_and_worst_groups():
    recs = [rec("linear", "walking", dr=0.012, dtheta=3.0, vel=0.06, dr_dot=0.08, swing=[0.9, 0.8, 0.7, 0.95]),
            rec("linear", "walking", start=1, dr=0.026, dtheta=5.5, vel=0.12, dr_dot=0.10, swing=[0.9, 0.8, 0.9, 0.95]),
            rec("circle", "walking", dr=0.02, vel=0.06, dr_dot=0.12, swing=[0.9, 0.6, 0.9, 0.9]),
            rec("gait_transfer", "walking", dr=0.02, vel=0.06, swing=[0.0, 0.0, 0.0, 0.0]),  # a trot: not scored
            rec("linear", "standing", dr=0.016, dtheta=2.0, height=0.45),
            rec("workspace_sweep", "standing", dr=0.035), rec("workspace_sweep", "walking", dr=0.07, vel=0.06),
            rec("chicken_head", "walking", dr=0.031, vel=0.06),
            rec("rotation", "standing", name="rotation_x", dtheta=4.0),
            rec("rotation", "standing", name="rotation_y", dtheta=8.5),
            *[rec("semicircle", "standing", start=k, dr=0.045, falls=int(k == 0)) for k in range(64)]]
    rows = rows_by_name(Evidence(recs=recs, nominal_height=0.538))
    walk = rows["walking, linear dr / dtheta"]
    assert walk.measured == "0.0190 / 4.25" and walk.met is False  # (0.012 + 0.026) / 2; (3 + 5.5) / 2 > 4 deg
    assert rows["walking, circle dr"].met  # 0.02 <= 0.025
    assert rows["standing, linear dr / dtheta"].met is False  # 0.016 m > 0.015 m
    assert rows["standing, semicircle (r 0.6 m) dr"].met  # 0.045 <= 0.05 (a fall's record still has its dr)
    assert rows["workspace sweep dr, standing"].met and rows["workspace sweep dr, walking"].met is False  # 0.07 > 0.06
    rot = rows["pure EE rotations (+-45 deg about each task axis), worst run"]
    assert rot.measured == "8.50 (rotation_y)" and rot.met is False
    dr_dot = rows["walking EE velocity error dr_dot (worst walking suite)"]
    assert dr_dot.measured == "0.120 (circle walking)" and dr_dot.met is False  # linear's is (0.08 + 0.10) / 2
    assert rows["chicken head: EE world drift, base +-0.2 m/s"].met is False  # 0.031 > 0.030
    vel = rows["base velocity tracking while walking"]  # the six walking records: (0.06 + 0.12 + 4 x 0.06) / 6
    assert vel.measured == "0.070" and vel.met
    swing = rows["gait: each foot's peak swing height / commanded, every walking suite (worst foot)"]
    assert swing.measured == "60% (LH, circle)" and swing.met is False  # linear's worst: RF, (0.7 + 0.9) / 2
    height = rows["torso height while tracking (worst suite)"]
    assert height.measured.startswith("0.450 m (-0.088; linear standing)") and height.met is False
    falls = rows["falls, every suite (worst suite), plane"]
    assert falls.measured == "1/64 (semicircle standing); 1/74 in all" and falls.met is False  # 1.6 % > 1 %
    assert rows["rough terrain (hardest level), walking: linear / circle dr"].met is None  # no rough records


def test_rough_terrain_rows():
    rough = [rec("linear", "walking", dr=0.02), rec("linear", "walking", start=1, dr=0.03),
             *[rec("circle", "walking", start=k, dr=0.028, falls=int(k == 0)) for k in range(32)]]
    rows = rows_by_name(Evidence(recs=[], rough=rough))
    dr = rows["rough terrain (hardest level), walking: linear / circle dr"]
    assert dr.measured == "0.0250 / 0.0280 m" and dr.met  # (0.02 + 0.03) / 2
    falls = rows["rough terrain (hardest level): falls (worst suite)"]
    assert falls.measured == "1/32 (circle walking); 1/34 in all" and falls.met is False  # 3.1 % > 2 %


def test_robustness_deploy_and_student_rows():
    teacher = [rec("linear", "standing", dr=0.02, dtheta=2.0), rec("circle", "standing", dr=0.04, dtheta=4.0)]
    robust = [rec("linear", "standing", dr=0.02), rec("linear", "standing", dr=0.029, perturbation="latency=1"),
              *[rec("linear", "standing", start=k, perturbation=push, falls=int(k == 0))
                for k in range(32) for push in ("push=0.5,every=3", "push=1,every=3")]]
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
    assert rows["pushes of 0.5 m/s every 3 s: falls (worst suite)"].met is False  # 1/32 = 3.1 % > 2 %
    assert rows["pushes of 1.0 m/s every 3 s: falls (worst suite)"].met  # 1/32 = 3.1 % <= 5 %
    late = rows["20 ms latency (1 control step): dr / unperturbed dr"]
    assert late.measured.startswith("1.45x") and late.met
    dep = rows["torch-free deploy loop at 1 kHz vs 400 Hz: change of mean dr / dtheta"]
    assert dep.measured.startswith("+15.0% / +30.0%") and dep.met is False
    # within 20 % but one fall more at 1 kHz: missed (and met with no fall more)
    for falls, met in ((1, False), (0, True)):
        fast = {"400 Hz newton": deploy["400 Hz newton"],
                "1000 Hz newton": [rec("linear", "standing", dr=0.022, dtheta=2.2, falls=falls)]}
        row = rows_by_name(Evidence(recs=teacher, sim_to_sim=fast))[dep.name]
        assert row.measured == f"+10.0% / +10.0%, falls {falls} vs 0" and row.met is met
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
    assert "| standing, linear dr / dtheta | <= 0.015 m / <= 4 deg | 0.0100 / 1.00 | 0.0095 m / 1.61 deg | yes |" in table
    assert table.strip().endswith("3 of 24 targets met, 0 missed, 21 not measured")
    assert table.startswith("**Not the protocol: 1 random start(s) per path, it needs >= 32")
    with pytest.raises(KeyError):  # records without their keys are a bug of the caller, not a silent row
        target_rows(Evidence(recs=[{"suite": "linear"}]))


def test_the_table_says_when_a_path_had_fewer_starts_than_the_protocol():
    full = [rec("linear", "standing", start=k) for k in range(32)]
    assert targets_table(Evidence(recs=full)).startswith("| | target |")
    short = full + [rec("circle", "standing", start=k) for k in range(31)]  # one path with 31 starts
    assert targets_table(Evidence(recs=short)).startswith("**Not the protocol: 31 random start(s) per path")


def test_the_targets_perturbations_are_spelled_as_parsed_and_in_the_standard_set():
    from envs.eval.perturb import STANDARD, parse
    from envs.eval.targets import TARGET_PERTURBATIONS

    for spec in TARGET_PERTURBATIONS:  # a record's perturbation is parse(spec).name: a row must match it
        assert parse(spec).name == spec and spec in {parse(s).name for s in STANDARD}
