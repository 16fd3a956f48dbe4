"""Export of a trained actor (with its observation normaliser) to ONNX and TorchScript
(docs/design.md, "Deployment card").

Both files take one input ``obs`` (B, obs_dim) with a dynamic batch axis B and return the deterministic
actions (B, num_actions). Every export is checked against torch on a random batch before it is kept: the
largest difference must be within EXPORT_TOLERANCE of the outputs' magnitude (max(1, max |torch output|)),
since float32 kernels that sum in another order differ by a few ulp of the values they produce -- a trained
normaliser maps a random batch to large inputs, and an absolute 1e-5 then rejected exact exports.
"""

from __future__ import annotations

import os

import numpy as np
import torch
from rsl_rl.models import MLPModel

from cfg.files import atomic_path

EXPORT_TOLERANCE = 1e-5  # relative to max(1, max |output|)


def _check_export(got: np.ndarray, expected: np.ndarray, what: str) -> float:
    """max |got - expected| / max(1, max |expected|); raises above EXPORT_TOLERANCE."""
    err = float(np.abs(got - expected).max()) / max(1.0, float(np.abs(expected).max()))
    if err > EXPORT_TOLERANCE:
        raise RuntimeError(f"{what} export differs from torch by {err:.2e} (relative) > {EXPORT_TOLERANCE}")
    return err


def export_onnx(policy: MLPModel, path: str, batch_check: int = 64, metadata: dict[str, str] | None = None) -> str:
    """Write ``policy`` as ONNX (opset 18, dynamic batch) and check it with onnxruntime. ``metadata``
    (string key/values, e.g. the deployment card of ``deploy.controller``) goes into the file's
    ``metadata_props``."""
    module = policy.as_onnx().to("cpu").eval()
    dummy = torch.zeros(2, module.input_size)
    with atomic_path(path) as tmp:
        torch.onnx.export(
            module, (dummy,), tmp, export_params=True, opset_version=18, input_names=["obs"], output_names=["actions"],
            dynamic_axes={"obs": {0: "batch"}, "actions": {0: "batch"}}, dynamo=False,
        )
        if metadata:
            import onnx

            model = onnx.load(tmp)
            for key, value in metadata.items():
                entry = model.metadata_props.add()
                entry.key, entry.value = key, value
            onnx.save(model, tmp)
        check_onnx(module, tmp, batch_check)
    return path


def export_jit(policy: MLPModel, path: str, batch_check: int = 64) -> str:
    """Write ``policy`` as TorchScript and check it against torch."""
    module = policy.as_jit().to("cpu").eval()
    scripted = torch.jit.script(module)
    with atomic_path(path) as tmp:
        scripted.save(tmp)
        loaded = torch.jit.load(tmp)
        x = torch.randn(batch_check, module.mlp[0].in_features)
        with torch.no_grad():
            _check_export(loaded(x).numpy(), module(x).numpy(), "TorchScript")
    return path


def check_onnx(module: torch.nn.Module, path: str, batch: int = 64) -> float:
    """Max |onnxruntime - torch| on a random batch relative to max(1, max |torch|); raises above the tolerance."""
    import onnxruntime as ort

    session = ort.InferenceSession(path, providers=["CPUExecutionProvider"])
    x = torch.randn(batch, module.input_size)
    with torch.no_grad():
        expected = module(x).numpy()
    got = session.run(["actions"], {"obs": x.numpy().astype(np.float32)})[0]
    return _check_export(got, expected, "ONNX")


def export_policy(policy: MLPModel, out_dir: str, formats=("onnx", "jit"),
                  metadata: dict[str, str] | None = None) -> dict[str, str]:
    """Export to ``out_dir/policy.onnx`` and/or ``out_dir/policy.pt``; returns {format: path}."""
    unknown = set(formats) - {"onnx", "jit"}
    if unknown:
        raise ValueError(f"unknown export formats {sorted(unknown)}; valid: onnx, jit")
    paths = {}
    if "onnx" in formats:
        paths["onnx"] = export_onnx(policy, os.path.join(out_dir, "policy.onnx"), metadata=metadata)
    if "jit" in formats:
        paths["jit"] = export_jit(policy, os.path.join(out_dir, "policy.pt"))
    return paths
