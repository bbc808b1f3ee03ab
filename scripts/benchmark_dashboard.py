#!/usr/bin/env python3
"""What the dashboard costs: perception latency and the simulator's rate, without the
dashboard, with it but no page open, with only a client of its camera stream (the server's
side of a page), and with a page open in headless chromium on the same machine.

    source catkin_ws/devel/setup.bash
    .venv/bin/python scripts/benchmark_dashboard.py [--frames 300] [--repeats 2] [--sim-seconds 20]

Starts its own roscore on a free port. Latency: ``scripts/benchmark_latency.py`` (image
stamp -> /relative_cone_px through ROS and the real cone_detector, 720x480 at 20 Hz), the
dashboard streaming the preview of the benchmark's detector (its ``~preview/compressed``, as
parking.launch's dashboard streams cone_detector's; ``--dashboard-args
"_preview_topic:=/none"`` makes it subscribe the raw camera topic instead, the way it did
before the preview). Simulator: ``parking.launch controller:=false`` with
``sim/rate_factor=0`` (flat out; ``--rate-factor 1`` paces it at real time, as users run
it) and perception, the real-time factor it reports (/tesse_sim/real_time_factor) and the
seg image rate [wall Hz] over ``--sim-seconds``.
The variants are interleaved ``--repeats`` times (this machine is shared: look at the
spread). During each latency run it also takes the CPU time of the dashboard's process and
of the browser's processes (chromedriver's tree) from /proc, as a share of one core: where
an open page's cost lies. Variant 5 (simulator runs only) is an idle rospy node instead
of the dashboard: what any extra node costs the simulator (its /clock subscription).
``--no-sim`` skips the simulator runs, ``--no-latency`` the
latency runs, ``--variants`` picks some (in that order within a round, e.g. ``1,0`` to see
whether the order matters).
Prints a table and writes ``--out`` (JSON).
"""
from __future__ import annotations
import unsourced_hint  # noqa: F401  (a one-line hint, not a traceback, when run unsourced)

import argparse
import json
import os
import re
import signal
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from benchmark_latency import NODE as BENCH_NODE, free_port  # noqa: E402

from visual_servoing_tesse.topics import load_topics  # noqa: E402

VARIANTS = ("no dashboard", "dashboard, no page", "dashboard + stream", "dashboard + page",
            "page, raw camera", "idle rospy node")
PAGE, STREAM, RAW_PAGE, IDLE = VARIANTS[3], VARIANTS[2], VARIANTS[4], VARIANTS[5]
#: a rospy node that does nothing but what rospy does for every node (it subscribes /clock
#: under /use_sim_time): the floor of what any extra node costs the simulator
IDLE_NODE = "import rospy; rospy.init_node('idle_node', anonymous=True); rospy.spin()"
#: the dashboard's params that make it subscribe the raw camera (no preview by that name)
RAW_CAMERA = ["_preview_topic:=/no_preview_here"]
BENCH_NS = "/latency_bench"


def cpu_seconds(pids) -> float:
    """utime + stime of these processes [s] (0 for one that is gone)."""
    tick = os.sysconf("SC_CLK_TCK")
    total = 0.0
    for pid in pids:
        try:
            with open(f"/proc/{pid}/stat") as fh:
                fields = fh.read().rsplit(")", 1)[1].split()
            total += (int(fields[11]) + int(fields[12])) / tick
        except (OSError, IndexError, ValueError):
            pass
    return total


def descendants(root: int):
    """``root`` and every process below it."""
    children = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as fh:
                ppid = int(fh.read().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        children.setdefault(ppid, []).append(int(d))
    out, todo = [], [root]
    while todo:
        p = todo.pop()
        out.append(p)
        todo.extend(children.get(p, []))
    return out


def wait_param(name: str, timeout: float):
    import rospy
    end = time.time() + timeout
    while time.time() < end:
        if rospy.has_param(name):
            return rospy.get_param(name)
        time.sleep(0.2)
    raise SystemExit(f"{name} did not appear in {timeout:.0f} s")


def stop(proc, timeout: float = 20.0) -> None:
    if proc is None or proc.poll() is not None:
        return
    try:
        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    except ProcessLookupError:
        pass


def start_dashboard(extra=()):
    import rospy
    if rospy.has_param("/dashboard/url"):
        rospy.delete_param("/dashboard/url")
    proc = subprocess.Popen(["rosrun", "visual_servoing_tesse", "dashboard_node.py",
                             "__name:=dashboard",
                             "_port:=0", *extra], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    return proc, wait_param("/dashboard/url", 60.0)


def open_page(url: str):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    opts.page_load_strategy = "eager"
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1600,1100"):
        opts.add_argument(arg)
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
    try:
        driver.get(url)
    except Exception:
        driver.quit()
        raise
    return driver


class StreamReader:
    """A client of the camera stream alone (no browser): what the server side costs."""

    def __init__(self, url: str):
        import threading
        self.stop = threading.Event()
        self.frames = 0
        self.thread = threading.Thread(target=self.run, args=(url.rstrip("/") + "/camera.mjpg",),
                                       daemon=True)
        self.thread.start()

    def run(self, url):
        import http.client
        import urllib.request
        try:
            with urllib.request.urlopen(url, timeout=30) as r:
                while not self.stop.is_set():
                    chunk = r.read(65536)
                    if not chunk:
                        break
                    self.frames += chunk.count(b"--frame")
        except (OSError, http.client.HTTPException):
            pass      # the dashboard was stopped under it

    def quit(self):
        self.stop.set()
        self.thread.join(5.0)


def latency_run(frames: int, watch=None):
    """The 720x480 median latency [ms], and the CPU share [% of one core] each of ``watch``
    ({name: root pid}, with its descendants) took meanwhile."""
    watch = watch or {}
    pids = {k: descendants(v) for k, v in watch.items()}
    c0 = {k: cpu_seconds(p) for k, p in pids.items()}
    t0 = time.time()
    out = subprocess.run([sys.executable, os.path.join(HERE, "benchmark_latency.py"),
                          "--frames", str(frames)], capture_output=True, text=True,
                         timeout=900)
    m = re.search(r"^720x480\s+\d+\s+\d+\s+([\d.]+)", out.stdout, re.M)
    if not m:
        raise SystemExit(f"benchmark_latency.py printed no 720x480 line:\n{out.stdout}"
                         f"\n{out.stderr[-2000:]}")
    wall = time.time() - t0
    cpu = {k: 100.0 * (cpu_seconds(pids[k]) - c0[k]) / wall for k in pids}
    return float(m.group(1)), cpu


def sim_run(variant: str, seconds: float, rate_factor: float = 0.0):
    import rospy
    from std_msgs.msg import Float32
    args = ["roslaunch", "visual_servoing_tesse", "parking.launch", "controller:=false",
            f"sim_args:=sim/rate_factor={rate_factor:g}", "dashboard_port:=0",
            f"dashboard:={'false' if variant in (VARIANTS[0], IDLE) else 'true'}"]
    if rospy.has_param("/dashboard/url"):
        rospy.delete_param("/dashboard/url")
    launch = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)
    driver = idle = None
    rtf, images = [], []
    subs = []
    try:
        if variant == IDLE:
            idle = subprocess.Popen([sys.executable, "-c", IDLE_NODE], stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL, start_new_session=True)
        elif variant != VARIANTS[0]:
            url = wait_param("/dashboard/url", 90.0)
            if variant == PAGE:
                driver = open_page(url)
            elif variant == STREAM:
                driver = StreamReader(url)
        # AnyMsg: count images without deserialising them
        topics = load_topics()
        subs.append(rospy.Subscriber(topics.seg_cam_topic, rospy.AnyMsg,
                                     lambda _m: images.append(time.time()), queue_size=5,
                                     buff_size=2 ** 24))
        subs.append(rospy.Subscriber(topics.rtf_topic, Float32,
                                     lambda m: rtf.append((time.time(), m.data)), queue_size=5))
        time.sleep(8.0)                   # start-up, page load
        t0 = time.time()
        time.sleep(seconds)
        t1 = time.time()
        r = [v for t, v in rtf if t0 <= t <= t1]
        n = [t for t in images if t0 <= t <= t1]
        return (statistics.mean(r) if r else float("nan")), len(n) / (t1 - t0)
    finally:
        for s in subs:
            s.unregister()
        if driver is not None:
            driver.quit()
        stop(idle)
        stop(launch, 30.0)
        time.sleep(2.0)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--sim-seconds", type=float, default=20.0)
    ap.add_argument("--rate-factor", type=float, default=0.0,
                    help="the simulator's sim/rate_factor (default 0: flat out; 1: paced at "
                         "real time, as users run it)")
    ap.add_argument("--no-sim", action="store_true", help="latency runs only")
    ap.add_argument("--no-latency", action="store_true", help="simulator runs only")
    ap.add_argument("--variants", default="0,1,2,3,4",
                    help="which variants, by index: " + ", ".join(
                        f"{i} = {v}" for i, v in enumerate(VARIANTS)))
    ap.add_argument("--dashboard-args", default="",
                    help="extra private params for the dashboard, e.g. '_fps:=15 _scale:=1'")
    ap.add_argument("--out", default=os.path.join(HERE, "..", "results", "dashboard",
                                                  "benchmark.json"))
    args = ap.parse_args()
    chosen = [VARIANTS[int(i)] for i in args.variants.split(",")]
    if args.rate_factor < 0:
        ap.error("--rate-factor must be >= 0")
    pace = "flat out" if args.rate_factor == 0 else f"rate_factor {args.rate_factor:g}"
    port = free_port()
    os.environ["ROS_MASTER_URI"] = f"http://127.0.0.1:{port}"
    core = subprocess.Popen(["roscore", "-p", str(port)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    results = {v: {"latency_ms": [], "rtf": [], "image_hz": [], "dashboard_cpu_pct": [],
                   "browser_cpu_pct": []} for v in chosen}
    try:
        import rosgraph
        import rospy
        end = time.time() + 30
        while not rosgraph.is_master_online():
            if time.time() > end:
                raise SystemExit("roscore did not come up")
            time.sleep(0.2)
        rospy.init_node("dashboard_bench", argv=sys.argv[:1], anonymous=True,
                        disable_signals=True)   # --dashboard-args are not ours
        shared = load_topics()
        bench_topics = [f"_seg_cam_topic:={BENCH_NS}/image",
                        f"_seg_cam_info_topic:={BENCH_NS}/camera_info",
                        f"_cone_box_topic:={BENCH_NS}{shared.cone_box_topic}",
                        f"_cone_px_topic:={BENCH_NS}{shared.cone_px_topic}",
                        f"_preview_topic:=/{BENCH_NODE}/preview/compressed",
                        *args.dashboard_args.split()]
        for rep in range(args.repeats):
            for variant in ([] if args.no_latency else [v for v in chosen if v != IDLE]):
                dash = driver = None
                watch = {}
                try:
                    if variant != VARIANTS[0]:
                        dash, url = start_dashboard(bench_topics + (
                            RAW_CAMERA if variant == RAW_PAGE else []))
                        watch["dashboard"] = dash.pid
                        if variant in (PAGE, RAW_PAGE):
                            driver = open_page(url)
                            watch["browser"] = driver.service.process.pid
                            time.sleep(3.0)
                        elif variant == STREAM:
                            driver = StreamReader(url)
                            time.sleep(1.0)
                    lat, cpu = latency_run(args.frames, watch)
                finally:
                    if driver is not None:
                        driver.quit()
                    stop(dash)
                results[variant]["latency_ms"].append(lat)
                results[variant]["dashboard_cpu_pct"].append(cpu.get("dashboard"))
                results[variant]["browser_cpu_pct"].append(cpu.get("browser"))
                print(f"[{rep + 1}/{args.repeats}] latency  {variant:<20} median {lat:.2f} ms"
                      + "".join(f", {k} {v:.1f} % CPU" for k, v in cpu.items()), flush=True)
            for variant in ([] if args.no_sim else [v for v in chosen if v != RAW_PAGE]):
                rtf, hz = sim_run(variant, args.sim_seconds, args.rate_factor)
                results[variant]["rtf"].append(rtf)
                results[variant]["image_hz"].append(hz)
                print(f"[{rep + 1}/{args.repeats}] simulator {variant:<20} real-time factor "
                      f"{rtf:.2f}, seg images {hz:.1f} Hz ({pace})", flush=True)
    finally:
        stop(core)
    print()
    def cpu(xs):
        return " / ".join("-" if x is None else f"{x:.0f}" for x in xs)

    for v in dict.fromkeys(chosen):
        r = results[v]
        print(f"{v}:")
        if r["latency_ms"]:
            print(f"  latency median [ms]     {' / '.join(f'{x:.2f}' for x in r['latency_ms'])}")
        if any(x is not None for x in r["dashboard_cpu_pct"]):
            print(f"  dashboard CPU [% core]  {cpu(r['dashboard_cpu_pct'])}")
        if any(x is not None for x in r["browser_cpu_pct"]):
            print(f"  browser CPU [% core]    {cpu(r['browser_cpu_pct'])}")
        if r["rtf"]:
            print(f"  sim RTF ({pace})".ljust(26) + " / ".join(f"{x:.2f}" for x in r["rtf"]))
            print(f"  seg images [wall Hz]    {' / '.join(f'{x:.0f}' for x in r['image_hz'])}"
                  "   (as this benchmark's own subscriber received them)")
    base = results.get(VARIANTS[0], {}).get("latency_ms")
    if base:
        print("\nlatency added, paired by repeat (variant - no dashboard) [ms]:")
        for v in (v for v in dict.fromkeys(chosen) if v != VARIANTS[0]):
            d = [x - b for x, b in zip(results[v]["latency_ms"], base)]
            results[v]["added_ms"] = d
            print(f"  {v:<22}{' / '.join(f'{x:+.2f}' for x in d)}"
                  f"   median {statistics.median(d):+.2f}")
    base = results.get(VARIANTS[0], {}).get("rtf")
    if base:
        print("\nsimulator's real-time factor, paired by repeat (variant / no dashboard):")
        for v in (v for v in dict.fromkeys(chosen) if v != VARIANTS[0] and results[v]["rtf"]):
            q = [x / b for x, b in zip(results[v]["rtf"], base)]
            results[v]["rtf_ratio"] = q
            print(f"  {v:<22}{' / '.join(f'{x:.2f}' for x in q)}"
                  f"   median {statistics.median(q):.2f}")
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump({"rate_factor": args.rate_factor, "variants": results}, fh, indent=2)
    print(f"written {os.path.normpath(args.out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
