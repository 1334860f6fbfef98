"""The layers hold: each package imports only the packages below it (geometry, control <-
display <- params <- brush <- effects <- scene <- output <- cli; render on display only),
nothing below the command line imports it, and the library packages parse no arguments."""

import ast
import importlib.util
import pkgutil

import pytest

import vecfx

# Every module of vecfx, found without importing it: name -> (is a package, source file).
MODULES = {info.name: (info.ispkg, importlib.util.find_spec(info.name).origin)
           for info in pkgutil.walk_packages(vecfx.__path__, "vecfx.")}


def imported_modules(name: str, is_package: bool, source: str) -> set[str]:
    """Every module an import statement of the source names, anywhere in it (inside
    functions too), relative imports resolved; `from A import B` counts as A and A.B."""
    package = (name if is_package else name.rpartition(".")[0]).split(".")
    found = set()
    with open(source, encoding="utf-8") as handle:
        tree = ast.parse(handle.read(), source)
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            target = node.module
            if node.level:
                base = package[:len(package) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            found.add(target)
            found.update(f"{target}.{alias.name}" for alias in node.names)
    return found


def _within(module: str, package: str) -> bool:
    return module == package or module.startswith(package + ".")


def test_the_import_reader_resolves_relative_and_nested_imports(tmp_path):
    source = tmp_path / "module.py"
    source.write_text("from .. import cli\n\ndef run():\n    from ..cli.common import UsageError\n\n"
                      "import argparse as parsing\n")
    found = imported_modules("vecfx.output.sheet", False, str(source))
    assert {"vecfx.cli", "vecfx.cli.common", "vecfx.cli.common.UsageError", "argparse"} <= found
    source.write_text("from .cli import main\n")
    assert "vecfx.output.cli" in imported_modules("vecfx.output.frames", False, str(source))
    assert "vecfx.output.cli" in imported_modules("vecfx.output", True, str(source))
    source.write_text("from ..cli import main\n")
    assert "vecfx.cli" in imported_modules("vecfx.output", True, str(source))


def test_every_module_is_found():
    assert {"vecfx.cli", "vecfx.cli.common", "vecfx.cli.render", "vecfx.cli.assess", "vecfx.output.frames",
            "vecfx.morph.keys", "vecfx.effects.river"} <= set(MODULES)


@pytest.mark.parametrize("name", [name for name in MODULES if not _within(name, "vecfx.cli")])
def test_nothing_outside_the_cli_imports_it(name):
    importing = sorted(module for module in imported_modules(name, *MODULES[name]) if _within(module, "vecfx.cli"))
    assert not importing, f"{name} imports {', '.join(importing)}"


# What each layer may import from vecfx (besides itself and vecfx.errors, which imports nothing).
ALLOWED = {
    "vecfx.geometry": (),
    "vecfx.control": ("vecfx.geometry",),
    "vecfx.params": ("vecfx.control", "vecfx.display"),
    "vecfx.display": ("vecfx.geometry", "vecfx.control"),
    "vecfx.camera": ("vecfx.control", "vecfx.params", "vecfx.geometry"),
    "vecfx.environment": ("vecfx.control", "vecfx.params", "vecfx.geometry"),
    "vecfx.render": ("vecfx.display", "vecfx.geometry"),
    "vecfx.brush": ("vecfx.geometry", "vecfx.control", "vecfx.params", "vecfx.display"),
    "vecfx.morph": ("vecfx.geometry", "vecfx.control", "vecfx.params", "vecfx.display"),
    "vecfx.composition": ("vecfx.display", "vecfx.camera"),
}
FORBIDDEN = {   # packages that may use much, but never these
    "vecfx.effects": ("vecfx.render", "vecfx.output", "vecfx.scene", "vecfx.cli", "vecfx.bench"),
    # Scene.render is the documented shortcut to the frame writer (imported when called).
    "vecfx.scene": ("vecfx.render", "vecfx.cli", "vecfx.bench"),
    "vecfx.output": ("vecfx.cli", "vecfx.bench"),
}


def _vecfx_imports(name: str) -> set[str]:
    """The vecfx modules `name` imports, as top-level layer names (vecfx.effects, vecfx.scene ...)."""
    return {".".join(module.split(".")[:2]) for module in imported_modules(name, *MODULES[name])
            if module.startswith("vecfx.") and len(module.split(".")) > 1}


def _layer(name: str) -> str:
    return ".".join(name.split(".")[:2])


@pytest.mark.parametrize("name", [name for name in MODULES if _layer(name) in ALLOWED])
def test_lower_layers_import_only_what_is_below_them(name):
    layer = _layer(name)
    allowed = {layer, "vecfx.errors", *ALLOWED[layer]}
    # `from vecfx.display import Color` names vecfx.display.Color: the layer is vecfx.display.
    extra = sorted(module for module in _vecfx_imports(name) if module not in allowed and module in
                   {_layer(known) for known in MODULES})
    assert not extra, f"{name} imports {', '.join(extra)}"


@pytest.mark.parametrize("name", [name for name in MODULES if _layer(name) in FORBIDDEN])
def test_effects_and_scene_stay_below_the_writers(name):
    wrong = sorted(_vecfx_imports(name) & set(FORBIDDEN[_layer(name)]))
    assert not wrong, f"{name} imports {', '.join(wrong)}"


@pytest.mark.parametrize("name", [name for name in MODULES
                                  if _within(name, "vecfx.output") or _within(name, "vecfx.morph")])
def test_output_and_morph_parse_no_arguments(name):
    assert not any(_within(module, "argparse") for module in imported_modules(name, *MODULES[name])), \
        f"{name} imports argparse"


def test_a_render_checks_its_frames_and_name_once(tmp_path, monkeypatch):
    """The command plans the render (shard, name pattern) and the frame writer takes the
    plan: neither check runs a second time."""
    from vecfx.cli import main
    from vecfx.output import frames as frames_module

    calls = []
    for name in ("check_pattern", "shard_frames"):
        real = getattr(frames_module, name)
        monkeypatch.setattr(frames_module, name,
                            lambda *args, name=name, real=real: calls.append(name) or real(*args))
    assert main(["render", "--effect", "river", "--size", "64x48", "--frames", "0:4", "--shard", "1/2",
                 "--out", str(tmp_path), "--quiet"]) == 0
    assert sorted(calls) == ["check_pattern", "shard_frames"]
    assert sorted(path.name for path in tmp_path.glob("*.png")) == ["frame_0000.png", "frame_0002.png"]


def test_a_refused_scheduler_stops_before_the_progress_bar(tmp_path, capsys):
    from vecfx.cli import main

    assert main(["render", "--effect", "river", "--size", "64x48", "--frames", "0:2", "--scheduler", "nowhere",
                 "--out", str(tmp_path / "out")]) == 2
    assert capsys.readouterr().err.splitlines() == [
        "vecfx: error: --scheduler 'nowhere': missing port number in address 'nowhere' (e.g. tcp://10.0.0.5:8786)"]
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_python_m_vecfx_cli_reports_a_command_s_usage_error(tmp_path):
    """Run as `python -m vecfx.cli`, a command's UsageError is the same class main catches
    (exit 2), not a second copy of the module's (an internal error)."""
    import subprocess
    import sys

    result = subprocess.run([sys.executable, "-m", "vecfx.cli", "lottie", "--effect", "river", "--out", "l.txt"],
                            capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr == "vecfx: error: --out 'l.txt': must end in .json\n"
