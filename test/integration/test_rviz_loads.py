#!/usr/bin/env python3
"""RViz loads the cell: the CellPanel plugin and every display of rviz/cell.rviz, headless.

Run by test/integration/rviz_loads.test (rostest: robot_description, joint_state_publisher and
robot_state_publisher are up). The test starts its own Xvfb on a free display and RViz with
software GL, publishes a small twin surface, scan cloud and plan markers in `workpiece`, and
reads RViz's console: the panel prints "CellPanel: ready" when constructed and
"CellPanel: displays: <ok>, <warnings>, <errors>" whenever the displays' status changes.
It passes when the panel loaded, every enabled display is OK, the panel saw that no
supervisor runs, and RViz printed no error.

Environment: LAAM_RVIZ_SCREENSHOT=<png> also saves a screenshot of the screen (ImageMagick).
"""
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest
import xml.etree.ElementTree as ET

import rospy
import rostest
import yaml
from geometry_msgs.msg import Point
from sensor_msgs import point_cloud2
from sensor_msgs.msg import PointCloud2, PointField
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

PKG = "laam_correction"
PKG_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # test/integration/ -> package
CONFIG = os.environ.get("LAAM_RVIZ_CONFIG", os.path.join(PKG_DIR, "rviz", "cell.rviz"))
TIMEOUT_S = 120.0  # software GL start-up on a loaded 2-core machine
SUMMARY_RE = re.compile(r"CellPanel: displays: (\d+) ok, (\d+) warning\(s\), (\d+) error\(s\)")
# ROS_ERROR lines, rviz's own "ERROR: ..." (e.g. undefined properties), failed plugins, and
# the panel's per-display error reports.
ERROR_RE = re.compile(r"\[ERROR\]|^ERROR|failed to load|has an error", re.IGNORECASE)


def enabled_displays(displays):
    """Enabled displays of an .rviz display list, groups recursed (as the panel counts them)."""
    count = 0
    for d in displays or []:
        if not d.get("Enabled", True):
            continue
        if d.get("Class") == "rviz/Group":
            count += enabled_displays(d.get("Displays"))
        count += 1
    return count


def start_xvfb():
    """Xvfb on the first free display of :90..:99 (other jobs may hold some)."""
    for n in range(90, 100):
        if os.path.exists("/tmp/.X%d-lock" % n) or os.path.exists("/tmp/.X11-unix/X%d" % n):
            continue
        proc = subprocess.Popen(["Xvfb", ":%d" % n, "-screen", "0", "1600x1000x24", "-nolisten", "tcp"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(100):
            if proc.poll() is not None:
                break
            if os.path.exists("/tmp/.X11-unix/X%d" % n):
                return proc, ":%d" % n
            time.sleep(0.1)
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    raise RuntimeError("no free X display in :90..:99 for Xvfb")


def stop(proc, sig=signal.SIGINT, wait_s=10.0):
    if proc is None or proc.poll() is not None:
        return
    proc.send_signal(sig)
    try:
        proc.wait(timeout=wait_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def surface_cloud(stamp, step, bump):
    """A 30 x 30 mm surface about 8 mm above the substrate, in metres, frame workpiece."""
    pts = []
    n = int(round(0.030 / step))
    for i in range(n + 1):
        for j in range(n + 1):
            x, y = -0.015 + i * step, -0.015 + j * step
            z = 0.008 + bump * math.sin(x * 400.0) * math.cos(y * 300.0)
            pts.append((x, y, z))
    fields = [PointField("x", 0, PointField.FLOAT32, 1), PointField("y", 4, PointField.FLOAT32, 1),
              PointField("z", 8, PointField.FLOAT32, 1)]
    return point_cloud2.create_cloud(Header(stamp=stamp, frame_id="workpiece"), fields, pts)


def plan_markers(stamp):
    """A hull (blue) and a zigzag with laser-on red / laser-off green lines, as the planner draws."""
    hull = Marker(header=Header(stamp=stamp, frame_id="workpiece"), ns="hull", id=0,
                  type=Marker.LINE_STRIP, action=Marker.ADD)
    hull.pose.orientation.w = 1.0
    hull.scale.x = 0.0004
    hull.color = ColorRGBA(0.2, 0.4, 1.0, 1.0)
    for a in range(0, 361, 30):
        hull.points.append(Point(0.008 * math.cos(math.radians(a)), 0.006 * math.sin(math.radians(a)), 0.0085))
    path = Marker(header=Header(stamp=stamp, frame_id="workpiece"), ns="toolpath", id=0,
                  type=Marker.LINE_LIST, action=Marker.ADD)
    path.pose.orientation.w = 1.0
    path.scale.x = 0.0003
    for k in range(-5, 6):
        y = k * 0.001
        on = (Point(-0.006, y, 0.0086), Point(0.006, y, 0.0086))
        off = (Point(0.006, y, 0.0086), Point(-0.006, y + 0.001, 0.0086))
        for seg, colour in ((on, ColorRGBA(1, 0, 0, 1)), (off, ColorRGBA(0, 0.8, 0, 1))):
            path.points.extend(seg)
            path.colors.extend([colour, colour])
    return MarkerArray(markers=[hull, path])


class RvizLoads(unittest.TestCase):
    def test_plugin_is_exported(self):
        """pluginlib finds rviz_plugins.xml, and it declares the class cell.rviz asks for."""
        out = subprocess.run(["rospack", "plugins", "--attrib=plugin", "rviz"], capture_output=True,
                             text=True, check=True).stdout
        paths = [line.split(" ", 1)[1].strip() for line in out.splitlines() if line.startswith(PKG + " ")]
        self.assertEqual(len(paths), 1, "package.xml of %s exports no rviz plugin:\n%s" % (PKG, out))
        classes = {c.get("name") for c in ET.parse(paths[0]).getroot().iter("class")}
        with open(CONFIG) as f:
            panels = [p["Class"] for p in yaml.safe_load(f)["Panels"] if p["Class"].startswith(PKG)]
        self.assertEqual(panels, ["laam_correction/CellPanel"])
        self.assertIn("laam_correction/CellPanel", classes)

    def run_rviz(self, config, expect_good, screenshot=None):
        """Runs RViz on `config` while publishing cloud and markers; returns its console text.

        Returns as soon as the panel has reported `expect_good` (all displays OK, or some
        error) for a few seconds, or after TIMEOUT_S."""
        xvfb, display = start_xvfb()
        log_file = tempfile.NamedTemporaryFile(prefix="rviz_", suffix=".log", delete=False)
        rviz = None
        text = ""
        try:
            env = dict(os.environ, DISPLAY=display, LIBGL_ALWAYS_SOFTWARE="1", ROSCONSOLE_STDOUT_LINE_BUFFERED="1")
            rviz_exe = shutil.which("rviz") or "/usr/bin/rviz"
            rviz = subprocess.Popen([rviz_exe, "-d", config], stdout=log_file, stderr=subprocess.STDOUT, env=env)
            deadline = time.time() + TIMEOUT_S
            settled_since = None
            while time.time() < deadline and not rospy.is_shutdown() and rviz.poll() is None:
                now = rospy.Time.now()
                self.pubs["twin"].publish(surface_cloud(now, 0.001, 0.0004))
                self.pubs["scan"].publish(surface_cloud(now, 0.0005, 0.0006))
                self.pubs["plan"].publish(plan_markers(now))
                with open(log_file.name, errors="replace") as f:
                    text = f.read()
                if "failed to load" in text:
                    break  # a plugin (the panel?) failed: nothing more will come
                summaries = SUMMARY_RE.findall(text)
                settled = bool(summaries) and "CellPanel: ready" in text and (
                    (summaries[-1][1:] == ("0", "0")) == expect_good)
                # Stay settled for a few seconds: a display may turn red only after its first message.
                settled_since = (settled_since or time.time()) if settled else None
                if settled_since and time.time() - settled_since > 4.0:
                    break
                time.sleep(0.5)
            if screenshot and rviz.poll() is None:
                subprocess.run(["import", "-display", display, "-window", "root", screenshot], check=False)
            self.assertIsNone(rviz.poll(), "RViz exited early:\n" + text[-4000:])
        finally:
            stop(rviz)
            stop(xvfb, signal.SIGTERM)
            log_file.close()
            os.unlink(log_file.name)
        return text

    @classmethod
    def setUpClass(cls):
        cls.pubs = {
            "twin": rospy.Publisher("/laam/twin/cloud", PointCloud2, queue_size=1, latch=True),
            "scan": rospy.Publisher("/laam/scan/cloud", PointCloud2, queue_size=1, latch=True),
            "plan": rospy.Publisher("/laam/plan/markers", MarkerArray, queue_size=1, latch=True),
        }

    def test_rviz_loads_panel_and_displays(self):
        with open(CONFIG) as f:
            expected = enabled_displays(yaml.safe_load(f)["Visualization Manager"]["Displays"])
        self.assertGreater(expected, 0)
        text = self.run_rviz(CONFIG, True, os.environ.get("LAAM_RVIZ_SCREENSHOT"))
        tail = "\n".join(text.splitlines()[-60:])
        self.assertIn("CellPanel: ready", text, "the CellPanel plugin did not load:\n" + tail)
        self.assertIn("the supervisor is not running", text,
                      "the panel did not notice the missing supervisor:\n" + tail)
        summaries = SUMMARY_RE.findall(text)
        self.assertTrue(summaries, "the panel reported no display status:\n" + tail)
        self.assertEqual(summaries[-1], (str(expected), "0", "0"),
                         "not every display is OK (expected %d ok):\n%s" % (expected, tail))
        errors = [l for l in text.splitlines() if ERROR_RE.search(l)]
        self.assertEqual(errors, [], "RViz reported errors:\n" + "\n".join(errors))

    def test_display_error_is_detected(self):
        """The check itself can fail: a fixed frame nobody publishes puts displays in error."""
        with open(CONFIG) as f:
            config = yaml.safe_load(f)
        config["Visualization Manager"]["Global Options"]["Fixed Frame"] = "no_such_frame"
        with tempfile.NamedTemporaryFile("w", prefix="broken_", suffix=".rviz", delete=False) as f:
            yaml.safe_dump(config, f)
        try:
            text = self.run_rviz(f.name, False)
        finally:
            os.unlink(f.name)
        summaries = SUMMARY_RE.findall(text)
        self.assertTrue(summaries, "the panel reported no display status:\n" + text[-4000:])
        self.assertNotEqual(summaries[-1][2], "0", "a broken fixed frame went unnoticed:\n" + text[-4000:])
        self.assertIn("has an error", text)


if __name__ == "__main__":
    rospy.init_node("test_rviz_loads", anonymous=True)
    rostest.rosrun(PKG, "rviz_loads", RvizLoads, sys.argv)
