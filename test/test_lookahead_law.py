"""The lookahead law is written once, in line_follower.launch's args: the offline runner
reads it from there (``scenarios.lookahead_law``) and roslaunch computes the same numbers
for the nodes (``--dump-params``, offline; skipped when the workspace is not built)."""
import os

import pytest

from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.evaluation.scenarios import (EvalConfig, lookahead_for_speed,
                                                        lookahead_law)

from test_launch_camera import SETUP, params


def test_the_runner_reads_the_law_from_the_launch_file(tmp_path):
    base, per_speed = lookahead_law()
    assert (base, per_speed) == (4.0, 0.5)
    cfg = EvalConfig()
    assert (cfg.lookahead_base, cfg.lookahead_per_speed) == (base, per_speed)
    assert lookahead_for_speed(2.0) == 5.0 and lookahead_for_speed(2.0, 3.0) == 4.0
    other = tmp_path / "other.launch"
    other.write_text('<launch><arg name="lookahead_base" default="2.5"/>'
                     '<arg name="lookahead_per_speed" default="1.0"/></launch>')
    assert lookahead_law(str(other)) == (2.5, 1.0)


@pytest.mark.parametrize("text", ["<launch/>", "<launch><arg name='lookahead_base' "
                                  "default='$(arg x)'/></launch>", "not xml"])
def test_a_launch_file_without_the_law_is_a_clear_error(tmp_path, text):
    bad = tmp_path / "bad.launch"
    bad.write_text(text)
    with pytest.raises(ConfigError, match="lookahead_base"):
        lookahead_law(str(bad))


@pytest.mark.skipif(not os.path.isfile(SETUP), reason=f"catkin workspace not built ({SETUP})")
@pytest.mark.parametrize("args,speed,base", [((), 2.0, None), (("speed:=4",), 4.0, None),
                                             (("speed:=3", "lookahead_base:=3"), 3.0, 3.0)])
def test_roslaunch_gives_the_nodes_what_the_runner_uses(args, speed, base):
    p = params("line_follower.launch", "sim:=none", *args)
    want = lookahead_for_speed(speed, base)
    assert p["/homography_node/lookahead_distance"] == pytest.approx(want)
    assert p["/line_finder/finder/tangent_at_m"] == pytest.approx(want)
