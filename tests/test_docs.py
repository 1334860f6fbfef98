"""The architecture page's worked example is real code: it registers, draws and checks."""

import re
import sys
import types
from pathlib import Path

import numpy as np
import pytest

import vecfx
from vecfx import effects

ARCHITECTURE = Path(__file__).parent.parent / "docs" / "architecture.md"


def _example_source() -> str:
    blocks = re.findall(r"```python\n(.*?)```", ARCHITECTURE.read_text(encoding="utf-8"), re.S)
    return next(block for block in blocks if '@register("bubbles"' in block)


def test_the_worked_example_effect_draws(monkeypatch):
    # The example is written as vecfx/effects/bubbles.py (relative imports): load it there.
    module = types.ModuleType("vecfx.effects.bubbles")
    module.__package__ = "vecfx.effects"
    monkeypatch.setitem(sys.modules, module.__name__, module)
    registry = effects.base.registry()
    monkeypatch.setitem(registry, "bubbles", None)      # removed again when the test ends
    exec(compile(_example_source(), "docs/architecture.md", "exec"), module.__dict__)
    scene = vecfx.Scene(width=320, height=240, frames=60)
    scene.add("bubbles")
    frame = scene.frame(40)
    (group,) = frame.root.children[0].children
    assert group.name == "bubbles"
    dots = group.children[0]
    assert len(dots.centers) > 5 and np.isfinite(dots.centers).all()
    # The defaults the page declares are what the effect drew with: the same frame with
    # those values given explicitly is the same drawing.
    explicit = vecfx.Scene(width=320, height=240, frames=60)
    explicit.add("bubbles", source=(0.5 * 320, 0.9 * 240), height=0.7 * 240, radius=0.7 * 240 / 60)
    given = explicit.frame(40).root.children[0].children[0].children[0]
    assert np.array_equal(given.centers, dots.centers) and np.array_equal(given.radii, dots.radii)


def test_no_tracked_file_points_outside_the_repository():
    """The specification the project was built from is not part of it: files a user gets
    cite the repository's own docs."""
    import subprocess

    root = Path(__file__).parent.parent
    try:
        listed = subprocess.run(["git", "ls-files"], cwd=root, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    outside = re.compile(r"EFFECTS\.md|DESIGN\.md|\.\./shared")
    found = [name for name in listed.split() if name.endswith((".py", ".md", ".toml", ".txt", ".cfg", ".html"))
             and outside.search((root / name).read_text(encoding="utf-8", errors="replace"))]
    assert not found, found
