"""Shared pytest fixtures: repo paths, the optional ../shared data."""
import os

import pytest

from paths import REPO
SHARED = os.path.normpath(os.path.join(REPO, "..", "shared"))


@pytest.fixture
def repo_root() -> str:
    return REPO


@pytest.fixture
def shared_dir() -> str:
    """../shared beside the repo; tests that need it skip with a reason when it is absent."""
    if not os.path.isdir(SHARED):
        pytest.skip(f"../shared not found at {SHARED}: course data tests skipped")
    return SHARED
