"""Run with a Python that has neither ROS nor the project's packages (a shell that never
sourced the workspace), every tool in scripts/ prints one line saying how to run it instead
of a ModuleNotFoundError traceback (scripts/unsourced_hint.py)."""
import os
import subprocess
import sys

import pytest

from paths import REPO
TOOLS = ["benchmark_cv", "benchmark_dashboard", "benchmark_latency", "benchmark_render",
         "check_tesse", "dashboard_node", "demo", "evaluate_perception", "image_republisher",
         "plot_errors", "teleop", "tesse_sim_node"]


@pytest.mark.parametrize("tool", TOOLS)
def test_an_unsourced_run_is_one_line(tool, tmp_path):
    script = os.path.join(REPO, "scripts", f"{tool}.py")
    # -S: no site-packages (no rospy, cv2, numpy, yaml); the script's folder stays on sys.path
    env = {"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)}
    out = subprocess.run([sys.executable, "-S", script, "--help"], capture_output=True,
                         text=True, timeout=120, env=env, cwd=str(tmp_path))
    assert out.returncode == 1, out.stdout + out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.stderr, out.stderr
    assert lines[0].startswith(f"{tool}.py: No module named "), lines[0]
    assert "source catkin_ws/devel/setup.bash" in lines[0]


def test_every_tool_imports_the_hint_first():
    for tool in TOOLS:
        with open(os.path.join(REPO, "scripts", f"{tool}.py")) as handle:
            imports = [ln for ln in handle if ln.startswith(("import ", "from "))
                       and "__future__" not in ln]
        assert imports[0].startswith("import unsourced_hint"), tool
