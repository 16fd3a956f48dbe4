"""torchrun with 2 CPU processes (gloo): the ranks start from different weights and collect different data
(other seeds); after 2 iterations every parameter is identical on both ranks, and has moved from where the
broadcast started it; a wall-time budget reached on one rank stops every rank at the same iteration."""

import os
import socket
import subprocess
import sys

import torch

WORKER = os.path.join(os.path.dirname(__file__), "ddp_worker.py")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_two_process_training_keeps_ranks_identical(tmp_path):
    cmd = [sys.executable, "-m", "torch.distributed.run", "--nproc_per_node=2", f"--master_port={free_port()}",
           WORKER, str(tmp_path)]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    r0, r1 = (torch.load(tmp_path / f"rank{r}.pt") for r in (0, 1))
    assert r0["lr"] == r1["lr"]
    assert r0["iterations"] == r1["iterations"] == 3  # 2, then 1 of the budgeted sitting on both ranks
    for part in ("actor", "critic"):
        assert r0[part].keys() == r1[part].keys()
        weights = [k for k in r0[part] if k.endswith("weight") and "normalizer" not in k]
        assert weights and any(not torch.equal(r0["init"][part][k], r1["init"][part][k]) for k in weights)
        for key in r0[part]:
            torch.testing.assert_close(r0[part][key], r1[part][key], rtol=0, atol=0, msg=f"{part}.{key}")
        # trained: every layer moved from rank 0's initial weights (the ones the broadcast gave both ranks)
        moved = {k: (r0[part][k] - r0["init"][part][k]).abs().max().item() for k in weights}
        assert min(moved.values()) > 1e-5, moved
    heads = {k.split(".")[1] for k in r0["critic"] if k.startswith("critics.")}
    assert heads == {"0", "1", "2"}  # one critic per reward group (loco, mani, cs), each trained and equal
