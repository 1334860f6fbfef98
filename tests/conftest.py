"""Test configuration: property tests are derandomised so CI runs are reproducible."""

import os
import sys

import pytest
from hypothesis import settings

sys.path.insert(0, os.path.dirname(__file__))

import helpers  # noqa: E402  (importable only once the folder above is on the path)

settings.register_profile("vecfx", derandomize=True, deadline=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "vecfx"))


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
    is a 500x400, seed-7 shot of one river layer on the river's own background."""
    return helpers.effect_scene
