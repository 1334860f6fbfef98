"""Effect registry: built-in models (one module each) plus `vecfx.effects` entry points."""

from __future__ import annotations

import importlib
import pkgutil
from importlib import metadata

from .base import Effect, FrameContext, ParamError, register, registry

_BUILTIN_SKIP = {"base"}
_PLUGIN_ERRORS: dict[str, str] = {}
_loaded = False


def _load() -> None:
    global _loaded
    if _loaded:
        return
    _loaded = True
    for module in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if module.name not in _BUILTIN_SKIP and not module.name.startswith("_"):
            try:
                importlib.import_module(f"{__name__}.{module.name}")
            except Exception as error:  # one broken module must not take every effect down
                _PLUGIN_ERRORS[module.name] = f"{type(error).__name__}: {error}"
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


__all__ = ["Effect", "FrameContext", "ParamError", "get", "names", "plugin_errors", "register", "registry"]
