"""Test configuration: property tests are derandomised so CI runs are reproducible, and the
system tools a few tests need (see system_tools.py) are fixtures.

A test that needs a program from outside the wheels asks for it by fixture: the fixture
gives its path, or skips the test naming the Debian package (fails it under
VECFX_SYSTEM_TOOLS=required). Every such test is marked `system_tools`, so
`pytest -m system_tools` runs just them.
"""

import os
import sys

import pytest
from hypothesis import settings

sys.path.insert(0, os.path.dirname(__file__))

import helpers  # noqa: E402  (importable only once the folder above is on the path)
import system_tools  # noqa: E402  (importable once the folder is on the path)

settings.register_profile("vecfx", derandomize=True, deadline=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "vecfx"))


def _system_tool(name: str) -> str:
    found = system_tools.find(name)
    if found is None:
        if system_tools.mode() == "required":
            pytest.fail(system_tools.missing_reason(name))
        pytest.skip(system_tools.missing_reason(name))
    return found


@pytest.fixture(scope="session")
def chromium() -> str:
    return _system_tool("chromium")


@pytest.fixture(scope="session")
def pdftoppm() -> str:
    return _system_tool("pdftoppm")


@pytest.fixture(scope="session")
def svg11_dtd() -> str:
    return _system_tool("svg11_dtd")


@pytest.hookimpl(tryfirst=True)      # before `-m` selects by marker
def pytest_collection_modifyitems(items):
    for item in items:
        if system_tools.TOOLS.keys() & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.system_tools)
            if {"chromium", "pdftoppm"} & set(item.fixturenames):      # they start a program
                item.add_marker(pytest.mark.slow)
def pytest_addoption(parser):
    parser.addoption("--regenerate-golden", action="store_true", default=False,
                     help="rewrite tests/golden/*.png from the current code instead of comparing with them "
                          "(after an intended visual change; look at the images before committing them)")


@pytest.fixture
def golden(request):
    """check_golden(name, frame) that honours --regenerate-golden."""
    regenerate = request.config.getoption("regenerate_golden")

    def check(name, frame, tolerance=2.0):
        helpers.check_golden(name, frame, regenerate=regenerate, tolerance=tolerance)
    return check


@pytest.fixture(scope="session")
def effect_scene():
    """The shared scene factory, helpers.effect_scene: effect_scene("river", speed=2.0)
    is a 500x400, seed-7 shot of one river layer on the river's own background (with a
    repr that is the same in every run)."""
    return helpers.SceneFactory()
