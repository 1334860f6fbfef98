"""Third-party effects through the `vecfx.effects` entry point.

The test makes two tiny distributions in a temporary folder — module files plus a
`.dist-info` with `entry_points.txt`, which importlib.metadata finds on sys.path exactly
as for a pip-installed package — one working and one broken, and runs the CLI in a
subprocess with that folder on PYTHONPATH (nothing is installed into the environment).
"""

import json
import os
import subprocess
import sys
import textwrap

import pytest

pytestmark = pytest.mark.slow        # every test runs the CLI in a subprocess

PLUGIN = '''
"""A tiny third-party effect: a row of dots."""
from dataclasses import dataclass

import numpy as np

from vecfx.display import Color, Dots, Group
from vecfx.effects.base import register
from vecfx.params import color, integer


@dataclass(frozen=True)
class BeadsParams:
    """A row of beads."""
    count: int = integer(7, "beads in the row", 1, 50)
    ink: Color = color("#c0392b", "bead colour")


@register("beads", BeadsParams, parts=("beads",), origin="vecfx-beads")
def draw(params, ctx):
    """A row of beads across the middle of the frame."""
    x = (np.arange(params.count) + 0.5) * ctx.width / params.count
    centers = np.stack([x, np.full(params.count, ctx.height / 2)], axis=-1)
    return [Group("beads", (Dots("beads", centers, np.full(params.count, ctx.size * 0.02), params.ink),))]
'''


def distribution(root, name, module, source, entry):
    (root / f"{module}.py").write_text(textwrap.dedent(source))
    info = root / f"{name}-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text(f"[vecfx.effects]\n{entry} = {module}\n")
    (info / "RECORD").write_text("")


@pytest.fixture(scope="module")
def plugins(tmp_path_factory):
    root = tmp_path_factory.mktemp("plugins")
    distribution(root, "vecfx_beads", "vecfx_beads", PLUGIN, "beads")
    distribution(root, "vecfx_broken", "vecfx_broken", "raise RuntimeError('this plugin is broken')\n", "broken")
    return root


def vecfx(plugins, *args, cwd=None):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(plugins), *filter(None, [env.get("PYTHONPATH")])])
    return subprocess.run([sys.executable, "-m", "vecfx.cli", *args], capture_output=True, text=True, env=env,
                          cwd=cwd)


def test_listing_shows_the_plugin_and_reports_the_broken_one(plugins):
    result = vecfx(plugins, "effects")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert any(line.startswith("beads") and "row of beads" in line for line in lines)
    assert any(line.startswith("river") for line in lines)                  # built-ins unaffected
    assert any(line.startswith("broken") and "plugin failed to load" in line and "this plugin is broken" in line
               for line in lines)
    detail = vecfx(plugins, "effects", "beads")
    assert detail.returncode == 0 and "count" in detail.stdout and "[1, 50]" in detail.stdout


def test_plugin_renders_from_the_cli_and_scene_files(plugins, tmp_path):
    result = vecfx(plugins, "render", "--effect", "beads", "--param", "count=5", "--frames", "0:2",
                   "--size", "160x128", "--format", "json", "--out", str(tmp_path / "cli"), "--quiet")
    assert result.returncode == 0, result.stderr
    frame = json.loads((tmp_path / "cli" / "frame_0001.json").read_text())
    dots = frame["root"]["children"][0]["children"][0]["children"][0]
    assert dots["type"] == "dots" and len(dots["centers"]) == 2 * 5 and dots["fill"] == "#c0392bff"
    scene = tmp_path / "beads.toml"
    scene.write_text('[scene]\nname = "beads"\nwidth = 160\nheight = 128\nframes = 2\n\n'
                     '[[layer]]\neffect = "river"\n\n[[layer]]\neffect = "beads"\n[layer.params]\ncount = 9\n')
    assert vecfx(plugins, "validate", str(scene)).returncode == 0
    result = vecfx(plugins, "render", str(scene), "--format", "svg", "--out", str(tmp_path / "scene"), "--quiet")
    assert result.returncode == 0, result.stderr
    assert 'id="beads"' in (tmp_path / "scene" / "frame_0000.svg").read_text()


def test_plugin_parameters_are_validated(plugins):
    result = vecfx(plugins, "render", "--effect", "beads", "--param", "count=99")
    assert result.returncode == 2 and "layer[0].params.count" in result.stderr


def test_a_broken_built_in_module_is_a_bug_not_an_unknown_effect(tmp_path, monkeypatch, capsys):
    """An error inside a built-in effect module must surface as vecfx's own bug (exit 1,
    module and line named), never as "unknown effect" (exit 2) as if the user mistyped."""
    import vecfx.effects as registry
    from vecfx import cli

    (tmp_path / "zz_broken.py").write_text("x = 1\ny = undefined_name\n")
    monkeypatch.setattr(registry, "__path__", [*registry.__path__, str(tmp_path)])
    monkeypatch.setattr(registry, "_loaded", False)
    with pytest.raises(registry.EffectModuleError) as caught:
        registry.names()
    assert caught.value.module == "vecfx.effects.zz_broken"
    assert "NameError" in str(caught.value) and "line 2" in str(caught.value)
    assert cli.main(["render", "--effect", "river", "--out", str(tmp_path / "out")]) == 1
    error = capsys.readouterr().err
    assert "vecfx.effects.zz_broken" in error and "undefined_name" in error and "unknown effect" not in error
    assert not (tmp_path / "out").exists()
    monkeypatch.undo()
    sys.modules.pop("vecfx.effects.zz_broken", None)
    assert "river" in registry.names()          # the real registry is whole again
