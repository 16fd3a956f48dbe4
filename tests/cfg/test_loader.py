"""The config system: typed loading, dotted overrides, frozen results, clear errors naming close choices."""

import dataclasses
import os
from dataclasses import dataclass, field
from typing import Literal

import pytest

from cfg import (ConfigError, TaskRegistry, TaskSpec, apply_overrides, config_diff, dump_yaml, from_dict,
                 load_yaml, to_dict)


@dataclass(frozen=True)
class TermCfg:
    weight: float
    params: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class SimCfg:
    num_envs: int = 16
    dt: float = 0.0025
    backend: Literal["mujoco", "warp"] = "mujoco"
    gains: tuple[float, ...] = (1.0, 2.0)


@dataclass(frozen=True)
class RootCfg:
    sim: SimCfg = SimCfg()
    terms: dict[str, TermCfg] = field(default_factory=dict)
    name: str = "x"


RAW = {"sim": {"num_envs": 8, "gains": [3, 4.5]}, "terms": {"ee_pos": {"weight": 5, "params": {"std": 0.1}}}}


def test_typed_and_frozen():
    cfg = from_dict(RootCfg, RAW)
    assert cfg.sim.num_envs == 8 and cfg.sim.dt == 0.0025 and cfg.sim.gains == (3.0, 4.5)
    assert isinstance(cfg.terms["ee_pos"].weight, float)
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.sim.num_envs = 3
    with pytest.raises(TypeError):
        cfg.terms["new"] = TermCfg(1.0)
    assert to_dict(cfg)["sim"]["gains"] == [3.0, 4.5]
    assert "num_envs: 8" in dump_yaml(cfg)


def test_unknown_key_names_closest():
    with pytest.raises(ConfigError, match=r"unknown key 'num_env' in 'sim'.*'num_envs'"):
        from_dict(RootCfg, {"sim": {"num_env": 3}})


def test_wrong_type_names_path_and_expected_type():
    with pytest.raises(ConfigError, match=r"'sim.num_envs' expects an int, got 'many' \(str\)"):
        from_dict(RootCfg, {"sim": {"num_envs": "many"}})
    with pytest.raises(ConfigError, match=r"'sim.dt' expects a float, got True"):
        from_dict(RootCfg, {"sim": {"dt": True}})
    with pytest.raises(ConfigError, match=r"'terms.ee_pos.weight' expects a float"):
        from_dict(RootCfg, {"terms": {"ee_pos": {"weight": [1]}}})


def test_bad_choice_names_closest():
    with pytest.raises(ConfigError, match=r"unknown choice 'wrap' in 'sim.backend'.*'warp'"):
        from_dict(RootCfg, {"sim": {"backend": "wrap"}})


def test_missing_required_key():
    with pytest.raises(ConfigError, match="missing required key 'terms.a.weight'"):
        from_dict(RootCfg, {"terms": {"a": {}}})


def test_dotted_overrides_are_yaml_parsed():
    raw = apply_overrides(RAW, ["sim.num_envs=64", "sim.gains=[1, 2, 3]", "terms.ee_pos.weight=2.5e-1"])
    cfg = from_dict(RootCfg, raw)
    assert cfg.sim.num_envs == 64 and cfg.sim.gains == (1.0, 2.0, 3.0) and cfg.terms["ee_pos"].weight == 0.25
    assert RAW["sim"]["num_envs"] == 8  # the input is not mutated


def test_override_errors():
    with pytest.raises(ConfigError, match=r"unknown key 'ee_pso' in 'terms'.*'ee_pos'"):
        apply_overrides(RAW, ["terms.ee_pso.weight=1"])
    with pytest.raises(ConfigError, match="not of the form"):
        apply_overrides(RAW, ["sim.num_envs"])
    with pytest.raises(ConfigError, match="is a value, not a section"):
        apply_overrides(RAW, ["sim.num_envs.x=1"])
    with pytest.raises(ConfigError, match="expects an int"):
        from_dict(RootCfg, apply_overrides(RAW, ["sim.num_envs=1.5"]))


def test_config_diff_lists_every_changed_leaf():
    old = {"sim": {"num_envs": 8, "gains": [1, 2]}, "terms": {"a": {"weight": 1.0}}, "name": "x"}
    new = {"sim": {"num_envs": 8, "gains": [1, 3]}, "terms": {"a": {"weight": 1.0}, "b": {"weight": 0.5}},
           "name": "x", "extra": None}
    assert config_diff(old, new) == ["sim.gains: [1, 2] -> [1, 3]", "terms.b: <absent> -> {weight: 0.5}",
                                     "extra: <absent> -> null"]
    assert config_diff(new, new) == []
    assert config_diff({"a": {"b": 1}}, {"a": 2}) == ["a: {b: 1} -> 2"]  # a section replaced by a value


def test_a_new_term_is_added_only_whole():
    raw = apply_overrides(RAW, ["terms.limits={weight: -5.0, params: {soft_ratio: 0.9}}"])
    cfg = from_dict(RootCfg, raw)
    assert cfg.terms["limits"].weight == -5.0 and cfg.terms["limits"].params == {"soft_ratio": 0.9}
    with pytest.raises(ConfigError, match=r"unknown key 'limits' in 'terms'"):
        apply_overrides(RAW, ["terms.limits.weight=-5"])  # a field of a term that does not exist
    with pytest.raises(ConfigError, match=r"unknown key 'nm_envs' in 'sim'"):
        apply_overrides(RAW, ["sim.nm_envs={a: 1}"])  # a whole mapping outside `terms` is still checked


def test_yaml_base_chain(tmp_path):
    (tmp_path / "base.yaml").write_text("sim:\n  num_envs: 4\n  dt: 0.01\nname: base\n")
    (tmp_path / "task.yaml").write_text("base: base.yaml\nsim:\n  num_envs: 32\n")
    raw = load_yaml(str(tmp_path / "task.yaml"))
    assert raw == {"sim": {"num_envs": 32, "dt": 0.01}, "name": "base"}


def test_registry_unknown_task_names_closest(tmp_path):
    reg = TaskRegistry()
    path = tmp_path / "t.yaml"
    path.write_text("sim:\n  num_envs: 2\n")
    reg.register(TaskSpec("anymal_d_arm", os.fspath(path), "AnymalDArm-v0", "test"))
    reg.register(TaskSpec("anymal_d_arm_stand", os.fspath(path), "AnymalDArmStand-v0", "test"))
    assert reg.load("anymal_d_arm", RootCfg, ["sim.num_envs=3"]).sim.num_envs == 3
    with pytest.raises(ConfigError, match=r"unknown task 'anymal_d_arm_stnd'.*'anymal_d_arm_stand'"):
        reg.get("anymal_d_arm_stnd")
    with pytest.raises(ValueError, match="already registered"):
        reg.register(TaskSpec("anymal_d_arm", os.fspath(path), "X-v0", "dup"))
