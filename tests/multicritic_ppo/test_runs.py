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
