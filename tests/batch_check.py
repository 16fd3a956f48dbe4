"""A check shared by the batched-controller tests (deploy.baselines); importable as `batch_check`."""

from __future__ import annotations

import numpy as np


def assert_batch_equals_alone(batch, alone, q, v, pos, rot, lin, ang, q_idx, restart: int, steps: int = 4) -> None:
    """Step ``batch`` (N robots) and each controller of ``alone`` (one robot each) on the same inputs for
    ``steps`` control steps, restarting robot ``restart`` at step 2 in both, and check that every robot gets
    exactly the targets it gets alone; the targets become the next states' joints (``q[:, q_idx]``)."""
    for step in range(steps):
        if step == 2:
            batch.reset(q[[restart]], [restart])
            alone[restart].reset(q[restart])
        targets = batch.step(q, v, pos, rot, lin, ang)
        for i, ctrl in enumerate(alone):
            v_i = None if v is None else v[i]
            np.testing.assert_allclose(targets[i], ctrl.step(q[i], v_i, pos[i], rot[i], lin[i], ang[i]), atol=1e-12)
        q[:, q_idx] = targets
