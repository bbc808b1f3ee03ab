#!/usr/bin/env python3
"""rostest, end to end in a real headless browser (Debian's chromium + chromedriver, selenium).

With the built-in simulator and perception running (parking.launch controller:=false
dashboard:=true dashboard_port:=0), the test opens the dashboard page and, as a user would:
0. before the page, the dashboard subscribes neither /clock nor odometry; with it, both;
1. the camera stream shows an image; pressing w in the page moves the car (odometry
   changes) and the camera image changes; space stops it;
2. Start controller: /parking_controller comes up, the page's plot receives /parking_error
   points and the phase shows;
3. clicking a slider sets that dynamic_reconfigure param (read back with dynparam);
4. Stop controller: the node goes away;
5. a malformed request gets a 4xx and JSON, never a traceback.
It saves the page's screenshot (controller running) to results/dashboard/dashboard_test.png.
"""
import functools
import json
import math
import os
import subprocess
import sys
import threading
import time
import unittest
import urllib.error
import urllib.request

import cv2
import numpy as np
import rosgraph
import rosnode
import rospkg
import rospy
import rostest
import yaml
from nav_msgs.msg import Odometry
from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from node_helpers import wait_until as poll  # noqa: E402

# [s] their predicates ask the dashboard or the browser: polled at 5 Hz
wait_until = functools.partial(poll, step=0.2)

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
PARAM = "k_speed"


def subscriptions(node: str):
    """The topics ``node`` subscribes, as the master knows them."""
    subs = rosgraph.Master("/dashboard_browser_test").getSystemState()[1]
    return {topic for topic, nodes in subs if node in nodes}


def decode_png(png: bytes) -> np.ndarray:
    return cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR).astype(np.float32)


class DashboardBrowserTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lock = threading.Lock()
        cls.pose = None
        rospy.Subscriber("/tesse/odom", Odometry, cls.on_odom, queue_size=5)
        cls.url = wait_until(lambda: rospy.get_param("/dashboard/url", None), 90.0,
                             "the dashboard's URL param")
        cls.subs_no_page = subscriptions("/dashboard")
        opts = webdriver.ChromeOptions()
        opts.binary_location = CHROMIUM
        opts.page_load_strategy = "eager"
        for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                    "--window-size=1600,1150", "--hide-scrollbars"):
            opts.add_argument(arg)
        cls.driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
        cls.driver.set_page_load_timeout(60)
        cls.driver.get(cls.url)

    @classmethod
    def tearDownClass(cls):
        try:
            if not cls.saved:
                cls.screenshot()
        finally:
            cls.driver.quit()

    saved = False

    @classmethod
    def screenshot(cls):
        """results/dashboard/dashboard_test.png: the page as a person sees it."""
        out = os.path.join(rospkg.RosPack().get_path("visual_servoing_tesse"), "results",
                           "dashboard")
        os.makedirs(out, exist_ok=True)
        path = os.path.join(out, "dashboard_test.png")
        cls.driver.execute_script("window.scrollTo(0, 0)")
        assert cls.driver.save_screenshot(path), f"could not save {path}"
        cls.saved = True

    @classmethod
    def on_odom(cls, msg):
        with cls.lock:
            cls.pose = (msg.pose.pose.position.x, msg.pose.pose.position.y)

    def js(self, script):
        return self.driver.execute_script(script)

    def camera_png(self):
        return decode_png(self.driver.find_element("id", "camera").screenshot_as_png)

    def post(self, path, body: bytes):
        req = urllib.request.Request(self.url.rstrip("/") + path, data=body, method="POST",
                                     headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(req, timeout=10) as r:
                return r.status, r.read().decode()
        except urllib.error.HTTPError as e:
            return e.code, e.read().decode()

    def test_0_no_page_no_clock(self):
        # no page yet: not even /clock (whose every subscriber costs the simulator a thread)
        self.assertNotIn("/clock", self.subs_no_page)
        self.assertNotIn("/tesse/odom", self.subs_no_page)
        wait_until(lambda: {"/clock", "/tesse/odom"} <= subscriptions("/dashboard"), 30.0,
                   "the page's subscriptions (/clock, odometry)")

    def test_1_teleop_moves_the_car_and_the_camera_changes(self):
        wait_until(lambda: self.js("return document.getElementById('camera').naturalWidth") > 0,
                   60.0, "the first camera frame")
        wait_until(lambda: self.js("return document.getElementById('link').textContent")
                   == "live", 30.0, "the websocket")
        wait_until(lambda: self.pose is not None, 30.0, "odometry")
        before_img = self.camera_png()
        with self.lock:
            before = self.pose
        body = self.driver.find_element("tag name", "body")
        ActionChains(self.driver).move_to_element(body).send_keys("ww").perform()
        wait_until(lambda: math.dist(self.pose, before) > 1.0, 30.0,
                   "the car to move 1 m after w w")
        diff = wait_until(lambda: float(np.abs(self.camera_png() - before_img).mean()) > 1.0
                          and float(np.abs(self.camera_png() - before_img).mean()), 20.0,
                          "the camera image to change")
        self.assertGreater(diff, 1.0)
        ActionChains(self.driver).send_keys(" ").perform()
        text = wait_until(lambda: "0.00 m/s" in self.js(
            "return document.getElementById('teleop-state').textContent") and True, 10.0,
            "the page to show the stop")
        self.assertTrue(text)
        with self.lock:
            stopped = self.pose
        time.sleep(2.0)
        self.assertLess(math.dist(self.pose, stopped), 1.5, "the car stops after space")

    def test_2_controller_start_plots_and_slider(self):
        self.driver.find_element("id", "ctl-start").click()
        wait_until(lambda: "/parking_controller" in rosnode.get_node_names(), 90.0,
                   "the controller node after Start")
        pts0 = int(self.js("return document.getElementById('plot').dataset.points || 0"))
        wait_until(lambda: int(self.js(
            "return document.getElementById('plot').dataset.points || 0")) > pts0 + 20,
            60.0, "plot points of /parking_error")
        wait_until(lambda: self.js("return document.getElementById('phase').textContent")
                   != "-", 30.0, "the controller's phase")
        slider = wait_until(lambda: self.driver.find_elements(
            "css selector", f"input[data-param={PARAM}]"), 60.0, "the params' sliders")[0]
        self.driver.execute_script("arguments[0].scrollIntoView({block: 'center'})", slider)
        lo, hi = float(slider.get_attribute("min")), float(slider.get_attribute("max"))
        width = slider.size["width"]
        # a user's click at 3/4 of the slider's width (offsets are from its centre)
        ActionChains(self.driver).move_to_element_with_offset(slider, int(width * 0.25), 0) \
            .click().perform()
        expect = lo + 0.75 * (hi - lo)

        def dynparam():
            out = subprocess.run(["rosrun", "dynamic_reconfigure", "dynparam", "get",
                                  "/parking_controller"], capture_output=True, text=True,
                                 timeout=30)
            return yaml.safe_load(out.stdout) if out.returncode == 0 else None
        value = wait_until(lambda: (lambda c: c and abs(c[PARAM] - expect) < 0.1 * (hi - lo)
                                    and c[PARAM])(dynparam()), 60.0,
                           f"dynparam to read {PARAM} near {expect:.3g}", step=1.0)
        shown = float(self.driver.find_element(
            "css selector", f".param[data-name={PARAM}] output").text)
        self.assertAlmostEqual(shown, value, delta=0.01 * max(1.0, abs(value)))
        status, text = self.post("/api/param", json.dumps({"name": PARAM,
                                                           "value": hi + 1.0}).encode())
        self.assertEqual(status, 400, text)
        self.assertIn("outside", text)
        time.sleep(1.0)
        self.screenshot()   # controller running: plots, phase, params

    def test_3_controller_stop(self):
        wait_until(lambda: self.driver.find_element("id", "ctl-stop").is_enabled(), 30.0,
                   "the Stop button")
        self.driver.find_element("id", "ctl-stop").click()
        wait_until(lambda: "/parking_controller" not in rosnode.get_node_names(), 60.0,
                   "the controller to stop")

    def test_4_bad_requests_get_4xx(self):
        for path, body in (("/api/teleop", b'{"key": "rm -rf"}'), ("/api/teleop", b"not json"),
                           ("/api/param", b'{"name": "k_speed", "value": 1e9}'),
                           ("/api/param", b'{"name": "nope", "value": 1}'),
                           ("/api/controller", b'{"action": "reboot"}'),
                           ("/api/series", b'{"topic": "/x", "field": "y"}'),
                           ("/api/teleop", b"x" * 10000)):
            status, text = self.post(path, body)
            self.assertTrue(400 <= status < 500, f"{path} {body[:40]!r}: {status} {text}")
            self.assertIn("error", json.loads(text))
            self.assertNotIn("Traceback", text)

    def test_5_ctrl_c_with_a_page_open_ends_the_dashboard_promptly(self):
        """A second dashboard with its camera stream open (a page), then SIGINT: it must
        exit by itself, well before roslaunch would escalate to SIGTERM (15 s) and with no
        traceback; before SHUTDOWN_TIMEOUT aiohttp waited 60 s for the stream to end."""
        import signal
        if rospy.has_param("/dashboard_sigint/url"):
            rospy.delete_param("/dashboard_sigint/url")
        proc = subprocess.Popen(["rosrun", "visual_servoing_tesse", "dashboard_node.py",
                                 "__name:=dashboard_sigint", "_port:=0"],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            url = wait_until(lambda: rospy.get_param("/dashboard_sigint/url", None), 60.0,
                             "the second dashboard's URL")
            stream = urllib.request.urlopen(url + "camera.mjpg", timeout=30)
            wait_until(lambda: b"--frame" in stream.read(4096), 30.0, "a camera frame")
            t0 = time.time()
            proc.send_signal(signal.SIGINT)
            try:
                out, _ = proc.communicate(timeout=12.0)
            except subprocess.TimeoutExpired:
                self.fail("the dashboard was still running 12 s after SIGINT with a page open")
            took = time.time() - t0
            stream.close()
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.communicate()
        self.assertLess(took, 12.0)
        self.assertNotIn("Traceback", out, out[-3000:])
        print(f"dashboard with an open stream: exited {took:.1f} s after SIGINT")

if __name__ == "__main__":
    rospy.init_node("dashboard_browser_test")
    rostest.rosrun("visual_servoing_tesse", "dashboard_browser", DashboardBrowserTest, sys.argv)
