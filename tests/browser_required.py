"""Whether a browser test that cannot run skips or fails.

``.ci/run`` sets ``STIFFKIT_REQUIRE_BROWSER=1``: there a browser test whose browser or packages
are missing fails the run instead of hiding behind a skip (a skipped browser test in CI is a
failure to notice). Elsewhere it skips, saying what to install. Used by every test that drives
Chromium (tests/test_viz_browser.py, tests/test_explorer_browser.py; tests/test_docs.py checks
that each of them does).
"""

from __future__ import annotations

import os

import pytest

#: set by .ci/run: in CI a browser test that cannot run is a failure, not a skip
REQUIRE_BROWSER = os.environ.get("STIFFKIT_REQUIRE_BROWSER") == "1"


def unavailable(why: str):
    """Skip with ``why`` — or fail, where the browser tests are required (CI)."""
    if REQUIRE_BROWSER:
        pytest.fail(f"STIFFKIT_REQUIRE_BROWSER=1 but {why}", pytrace=False)
    pytest.skip(why, allow_module_level=True)


def require(module: str, why: str):
    """``import module``, or :func:`unavailable` with ``why``."""
    try:
        return __import__(module)
    except ImportError:
        unavailable(why)
