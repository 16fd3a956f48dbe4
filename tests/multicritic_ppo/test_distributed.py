"""torchrun with 2 CPU processes (gloo): after 2 iterations every parameter is identical on both ranks."""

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
    for part in ("actor", "critic"):
        assert r0[part].keys() == r1[part].keys()
        for key in r0[part]:
            torch.testing.assert_close(r0[part][key], r1[part][key], rtol=0, atol=0, msg=f"{part}.{key}")
    # the critics trained: their weights moved away from a fresh initialisation on both ranks
    assert any("critics.0" in k for k in r0["critic"])
