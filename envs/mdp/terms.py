"""Configured terms: a name in a YAML term list -> a function of an MDP module and its checked parameters, and
``TermManager``, the shape the managers of such terms share (rewards, observations, terminations, randomization).

A term function is a public function of its module whose first parameter is ``env`` -- a name in the
manager's module (``envs.mdp.rewards``, ``envs.mdp.observations``, ``envs.mdp.terminations``,
``envs.mdp.randomization``) or ``"package.module:function"`` for one written anywhere else; the configured
parameters must be among its keyword parameters, and those without a default must be given. A manager that
takes class terms (the randomization's, which keep state between calls) also finds the public classes whose
constructor's first parameter is ``env``; their parameters are the constructor's, given once when the manager
builds them, and the instance is then called like a function.
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import ModuleType
from typing import Any

from cfg.loader import closest

Joints = str | tuple[str, ...] | list[str] | None  # a joint selection of a term (envs.scene.Scene.joint_ids)


def _takes_env(f) -> bool:
    params = list(inspect.signature(f).parameters)
    return bool(params) and params[0] == "env"


def term_functions(module: ModuleType, classes: bool = False) -> dict[str, Callable]:
    """The term functions of ``module``: its own public functions whose first parameter is ``env`` (with
    ``classes``, also its public classes whose constructor's first parameter is ``env``)."""
    out = {}
    for name, f in vars(module).items():
        own = getattr(f, "__module__", None) == module.__name__ and not name.startswith("_")
        kind = inspect.isfunction(f) or (classes and inspect.isclass(f))
        if own and kind and _takes_env(f):
            out[name] = f
    return out


def resolve_term(module: ModuleType, name: str, func_name: str | None, params: Mapping, where: str,
                 classes: bool = False, supplied: tuple[str, ...] = ()):
    """The function (or, with ``classes``, class) and checked parameters of one configured term; loud errors on
    mismatch. ``supplied``: the parameters after ``env`` that the manager passes itself (a function's ``ids``)."""
    func_name = func_name or name
    if ":" in func_name:  # package.module:function
        module_name, func_name = func_name.split(":", 1)
        try:
            module = importlib.import_module(module_name)
        except ImportError as err:
            raise ValueError(f"{where}: cannot import '{module_name}' ({err})") from None
    functions = term_functions(module, classes)
    if func_name not in functions:
        raise ValueError(f"{where}: no term function '{func_name}' in {module.__name__}; closest: "
                         f"{closest(func_name, list(functions))}")
    func = functions[func_name]
    sig = inspect.signature(func)
    accepted = [p for p in sig.parameters if p != "env" and not (p in supplied and inspect.isfunction(func))]
    for key in params:
        if key not in accepted:
            raise ValueError(f"{where}: '{func_name}' has no parameter '{key}'; valid: {accepted}")
    missing = [p for p in accepted if sig.parameters[p].default is inspect.Parameter.empty and p not in params]
    if missing:
        raise ValueError(f"{where}: '{func_name}' needs parameters {missing}")
    return func, dict(params)


@dataclass
class Term:
    """One resolved term: ``func(env, ..., **params)`` (a class term: its instance, ``params`` empty)."""

    name: str  # as the manager reports it (logs, ``term_names``)
    key: str  # the term's name in its list, the function's name unless ``cfg.func`` says another
    where: str  # its place in the config, for errors
    cfg: Any  # its configuration: ``func``, ``params`` and the manager's own fields
    func: Callable
    params: dict


class TermManager:
    """The shape of the managers of configured terms. ``terms`` in configuration order, each resolved and
    checked against ``module`` when the manager is built (an unknown function names the closest, a missing or
    unknown parameter fails in one line); ``term(name)`` finds one (closest names otherwise); ``set_params``
    gives a term new parameters over its configured ones, checked the same way (the curricula); ``reset(ids)``
    returns the log entries of the episodes that end for the envs ``ids``. Each manager adds what it computes
    (``compute`` for rewards, observations and terminations; ``reset`` / ``step`` stages for randomization)."""

    module: ModuleType  # where the terms' names resolve
    takes_classes = False  # class terms (built once with the env) allowed
    supplied: tuple[str, ...] = ()  # a term function's parameters after env that the manager passes (not configured)

    def __init__(self) -> None:
        self.terms: list[Term] = []

    def add(self, key: str, cfg: Any, where: str, name: str | None = None, env: Any = None) -> Term:
        """Resolve and append one configured term (``cfg.func``, ``cfg.params``); a class term is built with
        ``env``."""
        func, params = resolve_term(self.module, key, cfg.func, cfg.params, where, self.takes_classes, self.supplied)
        if inspect.isclass(func):
            func, params = func(env, **params), {}
        term = Term(name or key, key, where, cfg, func, params)
        self.terms.append(term)
        return term

    @property
    def term_names(self) -> list[str]:
        return [t.name for t in self.terms]

    def term(self, name: str, where: str = "") -> Term:
        """The term called ``name``; an error naming the closest otherwise (``where``: who asks)."""
        for t in self.terms:
            if t.name == name:
                return t
        raise ValueError(f"{where or type(self).__name__}: no term '{name}'; closest: "
                         f"{closest(name, self.term_names)} (configured: {self.term_names})")

    def set_params(self, term: Term, params: Mapping) -> None:
        """``term``'s configured parameters with ``params`` over them, checked against its function."""
        func, merged = resolve_term(self.module, term.key, term.cfg.func, {**term.cfg.params, **params}, term.where,
                                    supplied=self.supplied)
        term.func, term.params = func, merged

    def reset(self, ids) -> dict:
        """Log entries of the episodes that end for the envs ``ids`` (none by default)."""
        return {}
