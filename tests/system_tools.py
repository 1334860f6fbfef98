"""Programs and files from outside the wheels that a few tests use, and where they are.

The README's `pip install ".[test]" && pytest` must pass with only Python installed, so a
test that needs one of these skips, naming the Debian package, when it is missing.
VECFX_SYSTEM_TOOLS changes that for CI: `hidden` behaves as if none were installed (the
fresh-machine pass, even on a machine that has them), `required` fails instead of skipping
(the pass after installing them).
"""

from __future__ import annotations

import os
import shutil

SVG11_DTD = "/usr/share/xml/w3c-sgml-lib/schema/dtd/REC-SVG11-20110816/svg11.dtd"

# name -> (where it is, or None; what it is; the Debian package that provides it)
TOOLS = {
    "chromium": (lambda: shutil.which("chromium") or shutil.which("chromium-browser"), "Chromium", "chromium"),
    "pdftoppm": (lambda: shutil.which("pdftoppm"), "poppler's pdftoppm", "poppler-utils"),
    "svg11_dtd": (lambda: SVG11_DTD if os.path.exists(SVG11_DTD) else None, "the SVG 1.1 DTD", "w3c-sgml-lib"),
}


def mode() -> str:
    value = os.environ.get("VECFX_SYSTEM_TOOLS", "")
    if value not in ("", "hidden", "required"):
        raise ValueError(f"VECFX_SYSTEM_TOOLS must be 'hidden', 'required' or unset, got {value!r}")
    return value


def find(name: str) -> str | None:
    """Where the tool is, or None when it is missing (or hidden)."""
    return None if mode() == "hidden" else TOOLS[name][0]()


def missing_reason(name: str) -> str:
    _, what, package = TOOLS[name]
    if mode() == "hidden":
        return f"{what} is hidden (VECFX_SYSTEM_TOOLS=hidden)"
    return f"{what} is not installed (apt-get install {package})"


def missing_packages() -> list[str]:
    return [package for find, _, package in TOOLS.values() if find() is None]


if __name__ == "__main__":      # for CI: the Debian packages to install
    print(" ".join(missing_packages()))
