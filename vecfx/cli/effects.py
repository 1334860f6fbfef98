"""`vecfx effects`: the registered effects, or one effect's parameters and defaults."""

from __future__ import annotations

from .. import effects as effect_registry
from ..params import specs
from .common import EXIT_OK

COMMAND = "effects"
HELP = "list effects, or one effect's parameters"


def add_arguments(parser) -> None:
    parser.add_argument("name", nargs="?")


def run(args) -> int:
    if args.name:
        model = effect_registry.get(args.name)
        print(f"{model.name}: {model.doc}")
        if model.parts:
            print(f"groups: {', '.join(model.parts)}")
        print()
        instance = model.params()
        for key, spec in specs(model.params).items():
            default = spec.default_text(getattr(instance, key))
            units = f" [{spec.units}]" if spec.units else ""
            animated = " (animatable)" if spec.animatable else ""
            print(f"  {key}{units}: {spec.doc}")
            print(f"      default {default}; {spec.allowed()}{animated}")
        return EXIT_OK
    for name in effect_registry.names():
        print(f"{name:14s} {effect_registry.get(name).doc}")
    for name, error in effect_registry.plugin_errors().items():
        print(f"{name:14s} (plugin failed to load: {error})")
    return EXIT_OK
