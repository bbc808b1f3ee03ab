"""Shared pytest fixtures: repo paths, the optional ../shared data, the controller node's
module."""
import importlib.util
import os

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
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


@pytest.fixture
def node_module():
    """src/parking_controller.py loaded as a module (its tests fake rospy around it; they
    skip first where the workspace is not built)."""
    spec = importlib.util.spec_from_file_location(
        "parking_controller_node", os.path.join(REPO, "src", "parking_controller.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
