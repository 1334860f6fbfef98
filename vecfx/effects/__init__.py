"""Effect registry: built-in models (one module each) plus `vecfx.effects` entry points."""

from __future__ import annotations

import importlib
import pkgutil
import traceback
from importlib import metadata

from ..params import ParamError
from .base import Effect, FrameContext, register, registry

_BUILTIN_SKIP = {"base"}
_PLUGIN_ERRORS: dict[str, str] = {}
_loaded = False


class EffectModuleError(ImportError):
    """A built-in effect module failed to import: a bug in vecfx, never a user's typo."""

    def __init__(self, module: str, error: BaseException):
        super().__init__(f"built-in effect module {module} failed to import: {type(error).__name__}: {error}"
                         f"{_where(error)}")
        self.module = module


def _where(error: BaseException) -> str:
    """' (file.py, line N)' for the innermost frame of the error, as a traceback's last line has it."""
    if isinstance(error, SyntaxError) and error.filename:
        return f" ({error.filename}, line {error.lineno})"
    frames = traceback.extract_tb(error.__traceback__)
    return f" ({frames[-1].filename}, line {frames[-1].lineno})" if frames else ""


def _load() -> None:
    global _loaded
    if _loaded:
        return
    # Built-in modules are part of vecfx: an error there is a bug and is raised on every
    # call (not remembered as "loaded"), so it can never pass for an unknown effect.
    for module in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if module.name not in _BUILTIN_SKIP and not module.name.startswith("_"):
            name = f"{__name__}.{module.name}"
            try:
                importlib.import_module(name)
            except Exception as error:
                raise EffectModuleError(name, error) from error
    _loaded = True
    for entry in sorted(metadata.entry_points(group="vecfx.effects"), key=lambda e: e.name):
        try:
            entry.load()
        except Exception as error:  # a broken plugin is reported, never fatal
            _PLUGIN_ERRORS[entry.name] = f"{type(error).__name__}: {error}"


def get(name: str) -> Effect:
    _load()
    effects = registry()
    if name not in effects:
        raise ParamError("effect", f"unknown effect {name!r} (known: {', '.join(sorted(effects))})")
    return effects[name]


def names() -> list[str]:
    _load()
    return sorted(registry())


def plugin_errors() -> dict[str, str]:
    _load()
    return dict(_PLUGIN_ERRORS)


__all__ = ["Effect", "EffectModuleError", "FrameContext", "ParamError", "get", "names", "plugin_errors", "register",
           "registry"]
