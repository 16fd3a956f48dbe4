"""scripts/plot_runs.py turns TensorBoard logs into curves."""

import os
import sys

from torch.utils.tensorboard import SummaryWriter

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts"))
import plot_runs  # noqa: E402


def test_plot_runs_reads_event_files(tmp_path):
    runs = []
    for name, slope in (("2026-12-13_10-00-00_multi", 0.01), ("2026-12-13_10-00-01_single", 0.02)):
        run = tmp_path / name
        writer = SummaryWriter(str(run))
        for it in range(30):
            writer.add_scalar("metrics/ee_pos_error", 0.5 - slope * it, it)
            writer.add_scalar("metrics/base_vel_error", 0.2, it)
        writer.close()
        runs.append(str(run))
    data = plot_runs.load(runs[0], plot_runs.DEFAULT_TAGS)
    assert len(data["metrics/ee_pos_error"][0]) == 30
    assert abs(data["metrics/ee_pos_error"][1][-1] - (0.5 - 0.01 * 29)) < 1e-6
    assert plot_runs.label(runs[1]) == "single"
    out = tmp_path / "ablation.png"
    plot_runs.main([*runs, "--out", str(out), "--smooth", "5"])
    assert out.stat().st_size > 1000
