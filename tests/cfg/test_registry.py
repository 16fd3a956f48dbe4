"""Task discovery: a task file that cannot be read breaks only its own task (constructed cfg folders)."""

import glob
import os
import shutil
import subprocess
import sys
from dataclasses import dataclass

import pytest

import cfg
from cfg import ConfigError, TaskRegistry


@dataclass(frozen=True)
class SimCfg:
    num_envs: int = 16


@dataclass(frozen=True)
class RootCfg:
    sim: SimCfg = SimCfg()


BASE = "sim:\n  num_envs: 2\n"
GOOD = "task: {gym_id: Good-v0, description: a task}\nbase: base.yaml\nsim:\n  num_envs: 4\n"
# line 4, 0-based column 13 is the second ':' (2 spaces + 'num_envs' + ': 4'): PyYAML stops there
BROKEN = "task: {gym_id: Broken-v0, description: a task}\nbase: base.yaml\nsim:\n  num_envs: 4: 5\n"
BROKEN_ERROR = "line 4, column 14: not valid YAML (mapping values are not allowed here)"


def write(folder, **files):
    for name, text in files.items():
        (folder / f"{name}.yaml").write_text(text)
    return folder


def test_a_broken_task_file_breaks_only_its_own_task(tmp_path):
    write(tmp_path, base=BASE, good=GOOD, broken=BROKEN, header="task: {gym_id: Header-v0}\nsim: {}\n")
    tasks = TaskRegistry.discover(str(tmp_path))
    assert tasks.names() == ["good"] and tasks.load("good", RootCfg).sim.num_envs == 4
    for ask in (tasks.get, lambda name: tasks.load(name, RootCfg)):
        with pytest.raises(ConfigError) as err:
            ask("broken")
        assert str(err.value) == f"{tmp_path / 'broken.yaml'}, {BROKEN_ERROR}"
    with pytest.raises(ConfigError, match=r"header.yaml: the header must be 'task: \{gym_id: \.\.\., description"):
        tasks.get("header")
    with pytest.raises(ConfigError, match="unknown task 'brokn'; did you mean 'broken'"):
        tasks.get("brokn")


def test_a_task_whose_base_file_is_broken_names_the_base_and_its_line(tmp_path):
    write(tmp_path, base="sim:\n  num_envs: [2\n", good=GOOD)
    tasks = TaskRegistry.discover(str(tmp_path))
    assert tasks.names() == ["good"]
    with pytest.raises(ConfigError) as err:
        tasks.load("good", RootCfg)
    assert str(err.value).startswith(f"{tmp_path / 'good.yaml'}: {tmp_path / 'base.yaml'}, line 3, column 1: "
                                     "not valid YAML") and "\n" not in str(err.value)


def test_the_cfg_package_imports_with_a_broken_task_file_in_its_folder(tmp_path):
    """The registry is discovered when ``cfg`` is imported (every CLI imports it, also for --help): a copy of the
    package with a broken file beside the real task files imports, registers every real task, and names the
    broken file's line when that task is asked for."""
    package = tmp_path / "cfg"
    package.mkdir()
    for path in glob.glob(os.path.join(cfg.CFG_DIR, "*.py")) + glob.glob(os.path.join(cfg.CFG_DIR, "*.yaml")):
        shutil.copy(path, package)
    write(package, broken=BROKEN)
    script = ("import cfg\nprint(','.join(cfg.TASKS.names()))\n"
              "try:\n    cfg.TASKS.get('broken')\nexcept cfg.ConfigError as err:\n    print(err)\n")
    result = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == [",".join(cfg.TASKS.names()), f"{package / 'broken.yaml'}, {BROKEN_ERROR}"]
