"""The library's exceptions for values the caller gave that vecfx cannot use.

Library functions raise these (or a subclass next to the code that checks the value:
`PatternError`, `ManifestMismatch`, `KeysError`, ...) with a message that names the value
and what is allowed; the command line reports any of them as a user error, exit code 2.
This module imports nothing, so every layer may use it.
"""

from __future__ import annotations


class InputError(ValueError):
    """A value given to vecfx that it cannot use; the message says what is allowed."""


class MissingExtra(InputError, ImportError):
    """An optional extra (Dask, video) is not installed; the message says how to install it."""
