#!/usr/bin/env python3
"""rostest node: `rosrun visual_servoing_tesse NAME` finds exactly one executable per name.

For every script CMakeLists.txt installs for users (the nodes and the tools): rosrun resolves
it to one file, the devel space's relay, with no menu and no "File system loop" (the
workspace once linked the repo into its own src/, and rosrun's `find -L` looped through it).
Then each node is started through rosrun as a user would (its params are loaded by
rosrun.test) and must register with the master; each tool answers `--help` through rosrun.
"""
import os
import re
import signal
import subprocess
import time
import unittest

import rosgraph
import rospkg
import rospy
import rostest

PKG = "visual_servoing_tesse"
#: node script -> the node name it registers (the course's names)
NODES = {"cone_detector.py": "/cone_detector", "homography_node.py": "/homography_node",
         "line_finder.py": "/line_finder", "parking_controller.py": "/parking_controller",
         "drive_watchdog.py": "/drive_watchdog",
         "tesse_sim_node.py": "/tesse_sim", "image_republisher.py": "/image_republisher"}
#: tool script -> text its --help prints
TOOLS = ("benchmark_cv.py", "benchmark_latency.py", "benchmark_render.py", "demo.py",
         "evaluate.py", "evaluate_perception.py", "plot_errors.py")


def installed_scripts():
    """Base names of the scripts in CMakeLists.txt's first catkin_install_python block."""
    path = os.path.join(rospkg.RosPack().get_path(PKG), "CMakeLists.txt")
    with open(path) as handle:
        text = handle.read()
    block = re.search(r"catkin_install_python\(PROGRAMS(.*?)DESTINATION", text, re.S).group(1)
    return [os.path.basename(p) for p in block.split() if p.endswith(".py")]


def rosrun(*args, timeout=120.0):
    return subprocess.run(["rosrun", *args], stdin=subprocess.DEVNULL, capture_output=True,
                          text=True, timeout=timeout)


class RosrunTest(unittest.TestCase):
    def test_every_installed_script_resolves_to_one_relay(self):
        scripts = installed_scripts()
        self.assertGreaterEqual(len(scripts), 14, scripts)
        self.assertTrue(set(NODES) | set(TOOLS) <= set(scripts), scripts)
        for name in scripts:
            res = rosrun("--prefix", "echo", PKG, name)
            lines = res.stdout.split()
            self.assertEqual(res.returncode, 0, f"rosrun {PKG} {name}: {res.stdout}{res.stderr}")
            self.assertEqual(len(lines), 1, f"rosrun {PKG} {name} found: {res.stdout}")
            self.assertNotIn("loop", res.stderr, res.stderr)
            self.assertIn(os.path.join("devel", "lib", PKG, name), lines[0])
            self.assertTrue(os.access(lines[0], os.X_OK), lines[0])

    def test_tools_answer_help_through_rosrun(self):
        for name in TOOLS:
            res = rosrun(PKG, name, "--help")
            self.assertEqual(res.returncode, 0, f"{name}: {res.stdout[-2000:]}{res.stderr[-2000:]}")
            self.assertIn("usage:", res.stdout, name)
            self.assertNotIn("Traceback", res.stdout + res.stderr, name)
        # a launch helper resolves to its one relay under share/ (out of TAB completion)
        res = rosrun("--prefix", "echo", PKG, "launch_note.py")
        self.assertEqual(res.returncode, 0, res.stdout + res.stderr)
        self.assertEqual(len(res.stdout.split()), 1, res.stdout)
        self.assertIn(os.path.join("share", PKG, "libexec", "launch_note.py"), res.stdout)

    def test_nodes_start_through_rosrun(self):
        master = rosgraph.Master("/rosrun_test")
        for script, node in NODES.items():
            proc = subprocess.Popen(["rosrun", PKG, script], stdin=subprocess.DEVNULL,
                                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            try:
                deadline = time.time() + 90.0
                registered = False
                while time.time() < deadline and proc.poll() is None and not registered:
                    try:
                        master.lookupNode(node)
                        registered = True
                    except rosgraph.MasterError:
                        time.sleep(0.3)
            finally:
                if proc.poll() is None:
                    proc.send_signal(signal.SIGINT)
                try:
                    out, _ = proc.communicate(timeout=30)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    out, _ = proc.communicate()
            self.assertTrue(registered, f"rosrun {PKG} {script}: {node} never registered:\n"
                                        f"{out[-3000:]}")
            self.assertNotIn("Traceback", out, f"{script}:\n{out[-3000:]}")
            self.assertNotIn("non-unique", out, script)


if __name__ == "__main__":
    rospy.init_node("rosrun_test")
    rostest.rosrun(PKG, "rosrun_of_each_script", RosrunTest)
