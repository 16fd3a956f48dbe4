"""Configured terms: a name in a YAML term list -> a function of an MDP module and its checked parameters.

A term function is a public function of its module whose first parameter is ``env`` -- a name in the
manager's module (``envs.mdp.rewards``, ``envs.mdp.observations``) or ``"package.module:function"`` for one
written anywhere else; the configured parameters must be among its keyword parameters, and those without a
default must be given.
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable
from types import ModuleType

from cfg.loader import closest

Joints = str | tuple[str, ...] | list[str] | None  # a joint selection of a term (envs.scene.Scene.joint_ids)


def term_functions(module: ModuleType) -> dict[str, Callable]:
    """The term functions of ``module``: its own public functions whose first parameter is ``env``."""
    out = {}
    for name, f in vars(module).items():
        if inspect.isfunction(f) and f.__module__ == module.__name__ and not name.startswith("_"):
            params = list(inspect.signature(f).parameters)
            if params and params[0] == "env":
                out[name] = f
    return out


def resolve_term(module: ModuleType, name: str, func_name: str | None, params: dict, where: str):
    """The function and checked parameters of one configured term; loud errors on mismatch."""
    func_name = func_name or name
    if ":" in func_name:  # package.module:function
        module_name, func_name = func_name.split(":", 1)
        try:
            module = importlib.import_module(module_name)
        except ImportError as err:
            raise ValueError(f"{where}: cannot import '{module_name}' ({err})") from None
    functions = term_functions(module)
    if func_name not in functions:
        raise ValueError(f"{where}: no term function '{func_name}' in {module.__name__}; closest: "
                         f"{closest(func_name, list(functions))}")
    func = functions[func_name]
    sig = inspect.signature(func)
    accepted = [p for p in sig.parameters if p != "env"]
    for key in params:
        if key not in accepted:
            raise ValueError(f"{where}: '{func_name}' has no parameter '{key}'; valid: {accepted}")
    missing = [p for p in accepted if sig.parameters[p].default is inspect.Parameter.empty and p not in params]
    if missing:
        raise ValueError(f"{where}: '{func_name}' needs parameters {missing}")
    return func, dict(params)
