"""The array operations the shared evaluation code (``deploy.commander``, ``deploy.metrics``) is written in.

One definition serves two loops, each in its own arithmetic: the torch-free deploy loop runs it on numpy
float64 arrays (``NUMPY``), the env rollout on the env's float32 torch tensors on its device
(``envs.eval.arrays.TorchOps``), so an env evaluation computes exactly what torch computes and the deploy
loop stays free of torch. Either backend offers the same names:

    asarray(x)          numpy data -> an array of the backend's float type
    copy(x)             a copy of an array of the backend
    index(ids)          a list of ints -> an integer index array (empty allowed)
    zeros(shape, bool)  zeros of the float type (or bool)
    to_numpy(x)         -> a float64 numpy array
    stack, concat       along a new / the first axis
    clip(x, lo, hi), clamp_min(x, lo), sqrt, where(mask, a, b), zeros_like
    norm(x)             the 2-norm along the last axis
    amax(x)             the maximum over the first axis
    nonzero(mask)       the indices of the True entries of a 1-D mask
    reference_orientation(p)   (N, 3) -> (N, 4): the EE reference orientation at task-frame points
    lie                 the quaternion functions quat_mul, quat_conj, quat_apply, quat_apply_inv, slerp,
                        boxminus, quat_angle (``deploy.se3`` / ``envs.lie``)
"""

from __future__ import annotations

import numpy as np

from . import se3


class NumpyOps:
    """numpy, float64: the deploy loop's arithmetic."""

    lie = se3
    stack = staticmethod(np.stack)
    concat = staticmethod(np.concatenate)
    clip = staticmethod(np.clip)
    clamp_min = staticmethod(np.maximum)
    sqrt = staticmethod(np.sqrt)
    where = staticmethod(np.where)
    zeros_like = staticmethod(np.zeros_like)

    @staticmethod
    def asarray(x) -> np.ndarray:
        return np.asarray(x, dtype=np.float64)

    @staticmethod
    def copy(x) -> np.ndarray:
        return np.array(x, dtype=np.float64)

    @staticmethod
    def index(ids) -> np.ndarray:
        return np.asarray(ids, dtype=np.intp)

    @staticmethod
    def zeros(shape, boolean: bool = False) -> np.ndarray:
        return np.zeros(shape, dtype=bool if boolean else np.float64)

    @staticmethod
    def to_numpy(x) -> np.ndarray:
        return np.asarray(x, dtype=np.float64)

    @staticmethod
    def norm(x) -> np.ndarray:
        return np.linalg.norm(x, axis=-1)

    @staticmethod
    def amax(x) -> np.ndarray:
        return x.max(axis=0)

    @staticmethod
    def nonzero(mask) -> np.ndarray:
        return np.flatnonzero(mask)

    @staticmethod
    def reference_orientation(points) -> np.ndarray:
        return np.stack([se3.reference_orientation(p) for p in np.asarray(points).reshape(-1, 3)])


NUMPY = NumpyOps()
