"""Run folders: which sitting's config a checkpoint trained with (constructed folders, names only)."""

import os

from multicritic_ppo.runs import checkpoint_number, run_config, sitting_starts


def folder(tmp_path, *names):
    for name in names:
        (tmp_path / name).write_text("{}\n")
    return str(tmp_path)


def test_a_checkpoint_gets_the_config_of_the_sitting_that_trained_it(tmp_path):
    # first sitting trains iterations 0-4, a resume after 5 trains 5-8, one after 9 trains 9 on
    run = folder(tmp_path, "config.yaml", "config_resumed_5.yaml", "config_resumed_9.yaml", "config_resumed.yaml")
    assert sitting_starts(run) == [5, 9]
    picked = {k: os.path.basename(run_config(run, os.path.join(run, f"model_{k}.pt"))) for k in (0, 4, 5, 8, 9, 30)}
    assert picked == {0: "config.yaml", 4: "config.yaml", 5: "config_resumed_5.yaml", 8: "config_resumed_5.yaml",
                      9: "config_resumed_9.yaml", 30: "config_resumed_9.yaml"}
    # no iteration in the name (a shipped model.pt) or none given: the latest sitting's
    assert os.path.basename(run_config(run, os.path.join(run, "model.pt"))) == "config_resumed.yaml"
    assert os.path.basename(run_config(run)) == "config_resumed.yaml"


def test_folders_without_per_sitting_configs_keep_the_latest(tmp_path):
    legacy = folder(tmp_path, "config.yaml", "config_resumed.yaml")  # written before config_resumed_<s>.yaml
    assert sitting_starts(legacy) == []
    assert os.path.basename(run_config(legacy, os.path.join(legacy, "model_3.pt"))) == "config_resumed.yaml"
    (tmp_path / "config_resumed.yaml").unlink()
    assert os.path.basename(run_config(legacy, os.path.join(legacy, "model_3.pt"))) == "config.yaml"
    assert checkpoint_number("a/model_12.pt") == 12 and checkpoint_number("a/model.pt") is None
    assert checkpoint_number("a/model_12.pt.tmp") is None


def test_a_run_folder_has_one_writer(tmp_path, capsys):
    """The lock names its holder to a second writer (another open of the file: flock conflicts as between two
    processes), is removed when the holder's block ends, also by an exception, and is free again after."""
    import json
    import socket

    import pytest

    from multicritic_ppo.runs import LOCK_FILE, RunLocked, run_lock

    lock = tmp_path / LOCK_FILE
    with run_lock(str(tmp_path)):
        held = json.loads(lock.read_text())
        assert (held["pid"], held["host"]) == (os.getpid(), socket.gethostname())
        with pytest.raises(RunLocked, match=rf"{tmp_path} is being written by pid {os.getpid()} on "
                                            rf"{socket.gethostname()} \(since {held['since']}\)"):
            with run_lock(str(tmp_path)):
                pass
        assert json.loads(lock.read_text()) == held  # the refused writer changed nothing
    assert not lock.exists()
    with pytest.raises(RuntimeError, match="training failed"), run_lock(str(tmp_path)):
        raise RuntimeError("training failed")
    assert not lock.exists() and "warning" not in capsys.readouterr().out


def test_the_lock_of_a_dead_writer_is_taken_over_with_a_warning(tmp_path, capsys):
    """What a kill -9 leaves: the lock file with the dead writer's pid, its flock gone with the process."""
    import json
    import subprocess
    import sys

    from multicritic_ppo.runs import LOCK_FILE, run_lock

    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (tmp_path / LOCK_FILE).write_text(json.dumps({"pid": dead.pid, "host": "vm", "since": "2026-12-24T10:00:00"}))
    with run_lock(str(tmp_path)):
        assert json.loads((tmp_path / LOCK_FILE).read_text())["pid"] == os.getpid()
    assert capsys.readouterr().out == (f"warning: {tmp_path / LOCK_FILE}: taking over the lock of pid {dead.pid} on vm "
                                       "(since 2026-12-24T10:00:00), which ended without releasing it\n")
    assert not (tmp_path / LOCK_FILE).exists()
