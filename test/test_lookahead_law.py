"""The lookahead law is written once, in params/lookahead.yaml: the offline runner reads it
(``scenarios.lookahead_law``), line_follower.launch passes it to the nodes and roslaunch
computes the same numbers (``--dump-params``, offline; skipped when the workspace is not
built)."""
import os
import shutil

import pytest

from visual_servoing_tesse.config import PARAMS_DIR, ConfigError
from visual_servoing_tesse.evaluation.scenarios import (EvalConfig, lookahead_for_speed,
                                                        lookahead_law)

from test_launch_camera import SETUP, params


def test_the_runner_reads_the_law_from_the_params_file(tmp_path):
    base, per_speed = lookahead_law()
    assert (base, per_speed) == (4.0, 0.5)
    cfg = EvalConfig()
    assert (cfg.lookahead_base, cfg.lookahead_per_speed) == (base, per_speed)
    assert lookahead_for_speed(2.0) == 5.0 and lookahead_for_speed(2.0, 3.0) == 4.0
    for name in os.listdir(PARAMS_DIR):
        shutil.copy(os.path.join(PARAMS_DIR, name), tmp_path / name)
    (tmp_path / "lookahead.yaml").write_text("lookahead_base: 2.5  # [m]\n"
                                             "lookahead_per_speed: 1.0  # [s]\n")
    assert lookahead_law(str(tmp_path)) == (2.5, 1.0)
    cfg = EvalConfig(params_dir=str(tmp_path))
    assert (cfg.lookahead_base, cfg.lookahead_per_speed) == (2.5, 1.0)
    assert EvalConfig(params_dir=str(tmp_path), lookahead_base=3.0).lookahead_base == 3.0


@pytest.mark.parametrize("text,match", [("", "lookahead_base"),
                                        ("lookahead_base: 4.0\n", "lookahead_per_speed"),
                                        ("lookahead_base: x\nlookahead_per_speed: 0.5\n",
                                         "lookahead_base"),
                                        ("lookahead_base: 4.0\nlookahead_per_speed: 0.5\n"
                                         "lookahead: 6\n", "unknown")])
def test_a_law_file_without_the_law_is_a_clear_error(tmp_path, text, match):
    (tmp_path / "lookahead.yaml").write_text(text)
    with pytest.raises(ConfigError, match=match):
        lookahead_law(str(tmp_path))


@pytest.mark.skipif(not os.path.isfile(SETUP), reason=f"catkin workspace not built ({SETUP})")
@pytest.mark.parametrize("args,speed,base", [((), 2.0, None), (("speed:=4",), 4.0, None),
                                             (("speed:=3", "lookahead_base:=3"), 3.0, 3.0)])
def test_roslaunch_gives_the_nodes_what_the_runner_uses(args, speed, base):
    p = params("line_follower.launch", "sim:=none", *args)
    want = lookahead_for_speed(speed, base)
    assert p["/homography_node/lookahead_distance"] == pytest.approx(want)
    assert p["/line_finder/finder/tangent_at_m"] == pytest.approx(want)
