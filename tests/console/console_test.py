"""Issue 12 §3: the operator's console in a real browser (headless Chromium
driven by Selenium) against real objmem-server processes on loopback. What
the page does is checked through gRPC (the objmem CLI), not through the page.

Exits 77 (SKIPPED in ctest) when Chromium, ChromeDriver or Selenium is
missing, unless OBJMEM_REQUIRE_BROWSER=1 (CI), where that fails.
"""

import json
import os
import random
import struct
import subprocess
import sys
import tempfile
import time
import unittest

SERVER = os.environ["OBJMEM_SERVER_BINARY"]
CLI = os.environ["OBJMEM_CLI_BINARY"]
DATA = os.environ["OBJMEM_TEST_DATA_DIR"]
SCREENSHOT = os.environ.get("OBJMEM_CONSOLE_SCREENSHOT", "")
# The real table-top frame (shared/datasets/scenes).
SCENE = os.path.realpath(os.environ.get("OBJMEM_REAL_SCENE", "")) \
    if os.environ.get("OBJMEM_REAL_SCENE") else ""
CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
SKIP = 77

try:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.common.exceptions import (NoSuchElementException,
                                            StaleElementReferenceException)
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support import expected_conditions
    from selenium.webdriver.support.ui import Select, WebDriverWait
    MISSING = None
except ImportError as error:
    MISSING = f"python3-selenium is not installed ({error})"
if MISSING is None:
    for program, package in ((CHROMIUM, "chromium"), (CHROMEDRIVER, "chromium-driver")):
        if not os.access(program, os.X_OK):
            MISSING = f"{program} is missing (Debian package {package})"


def run(*args, check=True):
    done = subprocess.run(args, capture_output=True, text=True, timeout=60)
    if check and done.returncode != 0:
        raise AssertionError(f"{args} exited {done.returncode}: {done.stderr}")
    return done


def coloured_box_pcd(path, seed, colours, points=900):
    """A box (12 x 8 x 20 cm) whose points take the (r, g, b) colours of
    `colours`, [(rgb, weight)...], at random by weight, as an ASCII PCD with
    packed rgb."""
    rng = random.Random(seed)
    rgbs, weights = zip(*colours)
    half = (0.06, 0.04, 0.1)
    lines = []
    for _ in range(points):
        r, g, b = rng.choices(rgbs, weights)[0]
        packed = struct.unpack("f", struct.pack("I", (r << 16) | (g << 8) | b))[0]
        face = rng.randrange(3)
        point = [rng.uniform(-h, h) for h in half]
        point[face] = half[face] * rng.choice((-1, 1))
        lines.append("%.5f %.5f %.5f %.9g" % (point[0], point[1], point[2] + 0.8, packed))
    header = ("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\n"
              f"COUNT 1 1 1 1\nWIDTH {len(lines)}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
              f"POINTS {len(lines)}\nDATA ascii\n")
    with open(path, "w") as out:
        out.write(header + "\n".join(lines) + "\n")


def red_box_pcd(path, seed):
    """A red box nobody taught."""
    coloured_box_pcd(path, seed, [((220, 30, 30), 1)])


def count_pixels(browser, canvas_id, condition):
    """Pixels of the canvas `canvas_id` for which the JavaScript `condition`
    on r, g, b, a holds."""
    return browser.execute_script("""
        const source = document.getElementById(arguments[0]);
        const copy = document.createElement('canvas');
        copy.width = source.width; copy.height = source.height;
        const context = copy.getContext('2d');
        context.drawImage(source, 0, 0);
        const p = context.getImageData(0, 0, copy.width, copy.height).data;
        let count = 0;
        for (let i = 0; i < p.length; i += 4) {
          const [r, g, b, a] = [p[i], p[i + 1], p[i + 2], p[i + 3]];
          if (""" + condition + """) ++count;
        }
        return count;""", canvas_id)


def lit_pixels(browser, canvas_id):
    """Pixels of the canvas `canvas_id` that are not the background."""
    return count_pixels(browser, canvas_id,
                        "Math.abs(r - 20) + Math.abs(g - 26) + Math.abs(b - 33) > 12")


class Server:
    """objmem-server with its HTTP front door, on OS-chosen loopback ports."""

    def __init__(self, folder, *flags):
        os.makedirs(folder, exist_ok=True)
        self.data = os.path.join(folder, "data")
        port_file = os.path.join(folder, "port")
        http_port_file = os.path.join(folder, "http_port")
        self.log = open(os.path.join(folder, "server.log"), "w")
        # Port 0 for both: the server binds, then writes the ports it got.
        self.process = subprocess.Popen(
            [SERVER, "--listen", "127.0.0.1:0", "--data-dir", self.data,
             "--port-file", port_file, "--http-listen", "127.0.0.1:0",
             "--http-port-file", http_port_file, *flags],
            stdout=self.log, stderr=self.log)
        port = ""
        for _ in range(1000):
            if os.path.exists(port_file):
                with open(port_file) as text:
                    port = text.read().strip()
            if port:
                break
            time.sleep(0.01)
        with open(http_port_file) as text:
            self.http_port = int(text.read().strip())
        self.address = "127.0.0.1:" + port
        self.url = f"http://127.0.0.1:{self.http_port}/"

    def cli(self, *args, token=None):
        extra = ["--token", token] if token else []
        return run(CLI, *args, "--server", self.address, *extra)

    def cli_json(self, *args, token=None):
        return json.loads(self.cli(*args, "--json", token=token).stdout)

    def stop(self):
        self.process.terminate()
        self.process.wait(timeout=30)
        self.log.close()


def new_browser(profile):
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run", "--disable-quic",
                 # Software WebGL (SwiftShader): there is no GPU here.
                 "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
                 "--window-size=1400,1250", f"--user-data-dir={profile}"):
        options.add_argument(flag)
    return webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)


class BrowserTest(unittest.TestCase):
    """A server with tests/data imported, and a browser of its own."""
    FLAGS = ()

    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.TemporaryDirectory()
        folder = os.path.join(cls.dir.name, "server")
        cls.tokens = cls.make_tokens(os.path.join(folder, "data"))
        cls.admin = cls.tokens.get("admin")
        cls.server = Server(folder, *cls.FLAGS)
        cls.server.cli("info", token=cls.admin)  # waits until it serves
        cls.server.cli("import", DATA, token=cls.admin)
        cls.browser = new_browser(os.path.join(cls.dir.name, "profile"))
        cls.wait = WebDriverWait(cls.browser, 20)

    @classmethod
    def make_tokens(cls, data):
        return {}

    @classmethod
    def tearDownClass(cls):
        cls.browser.quit()
        cls.server.stop()
        cls.dir.cleanup()


class ConsoleTest(BrowserTest):
    def open_console(self):
        self.browser.get(self.server.url)
        self.wait.until(lambda b: b.find_elements(By.CSS_SELECTOR, "#categories li"))

    def upload(self, path):
        self.browser.find_element(By.ID, "recognize-file").send_keys(path)

    def categories_on_page(self):
        return {li.get_attribute("data-name"): int(li.get_attribute("data-count"))
                for li in self.browser.find_elements(By.CSS_SELECTOR, "#categories li")}

    def canvas_lit_pixels(self):
        """Pixels of #instance-view that are not the background."""
        return lit_pixels(self.browser, "instance-view")

    def test_1_overview_lists_the_imported_categories(self):
        self.open_console()
        expected = {c["name"]: c["instance_count"]
                    for c in self.server.cli_json("categories")["categories"]}
        self.assertEqual(sorted(expected), ["cocacola", "cup", "fork", "pepsi", "plate"])
        self.assertEqual(self.categories_on_page(), expected)
        self.assertIn("10 instances in 5 categories", self.browser.find_element(By.ID, "totals").text)
        robots = self.browser.find_element(By.CSS_SELECTOR, '#categories li[data-name="cup"] .robots')
        self.assertEqual(robots.text, "objmem-cli")

    def test_2_recognize_an_upload_then_correct_it(self):
        self.open_console()
        view = os.path.join(DATA, "pepsi", "pepsi_1.pcd")
        self.upload(view)
        result = self.wait.until(expected_conditions.visibility_of_element_located(
            (By.ID, "recognize-result")))
        grpc_answer = self.server.cli_json("recognize", view)["results"][0]
        self.assertEqual(result.text, grpc_answer["label"])
        self.assertEqual(result.text, "pepsi")
        self.assertEqual(len(self.browser.find_elements(By.CSS_SELECTOR, "#neighbours li")), 5)
        # The uploaded cloud is drawn.
        self.assertGreater(self.canvas_lit_pixels(), 100)
        # A person says it is a cocacola can: stored as a correction.
        self.browser.find_element(By.ID, "correct-label").send_keys("cocacola")
        self.browser.find_element(By.ID, "correct-button").click()
        self.wait.until(lambda b: "Corrected" in b.find_element(By.ID, "message").text)
        corrections = [i for i in self.server.cli_json("instances", "--category", "cocacola")["instances"]
                       if i["event"] == "correct"]
        self.assertEqual(len(corrections), 1)
        self.assertEqual(corrections[0]["robot_id"], "console")
        self.wait.until(lambda b: self.categories_on_page().get("cocacola") == 3)

    def test_3_teach_a_new_category_that_grpc_then_recognizes(self):
        self.open_console()
        box = os.path.join(self.dir.name, "red_box.pcd")
        red_box_pcd(box, seed=1)
        self.upload(box)
        self.wait.until(expected_conditions.visibility_of_element_located((By.ID, "teach-label")))
        self.browser.find_element(By.ID, "teach-label").send_keys("red box")
        self.browser.find_element(By.ID, "teach-button").click()
        self.wait.until(lambda b: "Taught" in b.find_element(By.ID, "message").text)
        other_view = os.path.join(self.dir.name, "red_box_2.pcd")
        red_box_pcd(other_view, seed=2)
        answer = self.server.cli_json("recognize", other_view)["results"][0]
        self.assertEqual(answer["label"], "red box")
        self.wait.until(lambda b: "red box" in self.categories_on_page())

    def test_4_a_stored_instance_is_drawn_in_3d(self):
        self.open_console()
        first = self.server.cli_json("instances", "--category", "plate")["instances"][0]
        self.wait.until(lambda b: self.click(
            f'#instances tr[data-id="{first["instance_id"]}"] button.view'))
        self.wait.until(lambda b: f'instance {first["instance_id"]}' in
                        b.find_element(By.ID, "view-caption").text)
        self.assertGreater(self.canvas_lit_pixels(), 100)
        # Dragging orbits: the picture changes.
        before = self.browser.execute_script(
            "return document.getElementById('instance-view').toDataURL()")
        canvas = self.browser.find_element(By.ID, "instance-view")
        webdriver.ActionChains(self.browser).click_and_hold(canvas).move_by_offset(120, 40) \
            .release().perform()
        after = self.browser.execute_script(
            "return document.getElementById('instance-view').toDataURL()")
        self.assertNotEqual(before, after)

    def click(self, css):
        """Clicks what `css` selects, once it is there; False while it is
        not (or was re-rendered under the click), for WebDriverWait."""
        try:
            self.browser.find_element(By.CSS_SELECTOR, css).click()
            return True
        except (NoSuchElementException, StaleElementReferenceException):
            return False

    def instance_rows(self):
        """The instance table's rows as text, read at once (the page
        re-renders the table while it refreshes)."""
        return self.browser.execute_script("""
            return [...document.querySelectorAll('#instances tr')].map(
                row => [...row.cells].map(cell => cell.textContent));""")

    def test_5_instances_filter_by_category_and_robot(self):
        self.open_console()
        self.browser.find_element(By.CSS_SELECTOR, '#categories li[data-name="fork"]').click()
        self.wait.until(lambda b: {row[1] for row in self.instance_rows()} == {"fork"})
        rows = self.instance_rows()
        self.assertEqual(len(rows), 2)
        self.assertEqual(rows[0][3], "teach")

    def test_6_a_file_that_is_not_a_cloud_changes_nothing(self):
        self.open_console()
        before = self.server.cli_json("info")["instance_count"]
        junk = os.path.join(self.dir.name, "notes.pcd")
        with open(junk, "w") as out:
            out.write("these are my shopping notes, not a point cloud\n")
        self.upload(junk)
        error = self.wait.until(expected_conditions.visibility_of_element_located(
            (By.ID, "recognize-error")))
        self.assertIn("notes.pcd is not a point cloud", error.text)
        self.assertIn("PCD", error.text)
        self.assertFalse(self.browser.find_element(By.ID, "recognition").is_displayed())
        self.assertEqual(self.server.cli_json("info")["instance_count"], before)

    def live_cells(self, rpc):
        """The live panel's cells for one RPC, or None: read in one script,
        since the panel replaces its rows as it refreshes (an element found
        a moment before may be gone)."""
        return self.browser.execute_script("""
            const row = document.querySelector(
                '#live tr[data-rpc="' + arguments[0] + '"]');
            return row ? Array.from(row.querySelectorAll('td'),
                                    c => c.textContent.trim()) : null;""", rpc)

    def test_7_live_panel_shows_rates_and_latencies(self):
        self.open_console()
        for _ in range(5):
            self.server.cli("recognize", os.path.join(DATA, "cup", "cup_0.pcd"))
        self.wait.until(lambda b: (self.live_cells("Recognize") or ["", "—"])[1] != "—")
        cells = self.live_cells("Recognize")
        self.assertGreaterEqual(int(cells[5]), 5)
        self.assertGreaterEqual(float(cells[1]), 0.0)

    def copies_of_the_real_frame(self, name, count):
        """`count` files of the real table-top frame (a camera's frames of
        a still table), or the test skipped where the dataset is absent."""
        if not os.path.exists(SCENE):
            if os.environ.get("OBJMEM_REQUIRE_DATASET") == "1":
                self.fail(f"the real scene is required but absent: {SCENE}")
            self.skipTest("shared/datasets/scenes is absent")
        frames = []
        for k in range(count):
            frames.append(os.path.join(self.dir.name, f"{name}_{k}.pcd"))
            with open(SCENE, "rb") as source, open(frames[-1], "wb") as copy:
                copy.write(source.read())
        return frames

    def teach_track(self, track, label):
        """Clicks the track's item and teaches it `label` in the panel; the
        instances the CLI then lists under that label."""
        track_id = track.get_attribute("data-track-id")
        track.click()
        self.wait.until(expected_conditions.visibility_of_element_located(
            (By.ID, "tracks-teach-label")))
        self.browser.find_element(By.ID, "tracks-teach-label").send_keys(label)
        self.browser.find_element(By.ID, "tracks-teach-button").click()
        self.wait.until(lambda b: f"Taught track #{track_id} as '{label}'" in
                        b.find_element(By.ID, "message").text)
        return self.server.cli_json("instances", "--category", label)["instances"]

    def scene_pixels(self, canvas_id, script):
        return count_pixels(self.browser, canvas_id, script)

    def test_9_a_scene_shows_its_objects_boxed_and_teaches_from_one(self):
        if not os.path.exists(SCENE):
            if os.environ.get("OBJMEM_REQUIRE_DATASET") == "1":
                self.fail(f"the real scene is required but absent: {SCENE}")
            self.skipTest("shared/datasets/scenes is absent")
        self.open_console()
        self.browser.find_element(By.ID, "scene-file").send_keys(SCENE)
        items = WebDriverWait(self.browser, 60).until(
            lambda b: b.find_elements(By.CSS_SELECTOR, "#scene-objects li[data-index]"))
        # Issue 43 §4: the VGA frame, sent once and answered in binary, is
        # drawn from the file picked to the frame on the canvas in (the
        # page's own measure; BENCHMARKS.md has its figures): a guard
        # against the 20 s of a frame parsed as JSON numbers.
        shown = float(self.browser.execute_script("return document.body.dataset.sceneShownMs"))
        print(f"scene frame shown in {shown:.0f} ms", file=sys.stderr)
        self.assertLess(shown, 3000)
        answer = self.server.cli_json("recognize-scene", SCENE)["scenes"][0]
        self.assertEqual(len(answer["objects"]), 1)
        self.assertEqual(len(items), 1)
        expected = answer["objects"][0]
        self.assertEqual(items[0].get_attribute("data-label"),
                         expected["label"] if expected["known"] else "unknown")
        self.assertIn("1 objects", self.browser.find_element(By.ID, "scene-caption").text)
        # The frame is drawn, the mug's box in yellow, its label on the overlay.
        self.assertGreater(self.scene_pixels(
            "scene-view", "Math.abs(r - 21) + Math.abs(g - 26) + Math.abs(b - 34) > 12"), 10_000)
        self.assertGreater(self.scene_pixels("scene-view", "r > 200 && g > 170 && b < 90"), 50)
        self.assertGreater(self.scene_pixels("scene-labels", "a > 0"), 100)
        # Clicking the object selects it; Teach as new stores its points.
        items[0].click()
        self.wait.until(expected_conditions.visibility_of_element_located(
            (By.ID, "scene-teach-label")))
        self.assertGreater(self.scene_pixels("scene-view", "r > 200 && g < 140 && b < 90"), 50)
        if SCREENSHOT:  # the README's picture of the scene panel
            panel = self.browser.find_element(By.ID, "scene-panel")
            panel.screenshot(os.path.join(os.path.dirname(SCREENSHOT), "console_scene.png"))
        self.browser.find_element(By.ID, "scene-teach-label").send_keys("table mug")
        self.browser.find_element(By.ID, "scene-teach-button").click()
        self.wait.until(lambda b: "Taught 'table mug' from the scene" in
                        b.find_element(By.ID, "message").text)
        taught = self.server.cli_json("instances", "--category", "table mug")["instances"]
        self.assertEqual(len(taught), 1)
        self.assertEqual(taught[0]["event"], "teach")
        self.assertEqual(taught[0]["point_count"], answer["objects"][0]["point_count"])
        again = self.server.cli_json("recognize-scene", SCENE)["scenes"][0]["objects"][0]
        self.assertEqual(again["label"], "table mug")
        self.assertEqual(again["distance"], 0)

    def test_9b_frames_become_tracks_and_a_clicked_track_is_taught(self):
        """Issue 43 §4: frames picked together run through one session; the
        mug keeps its track id, the sightings table says where it was seen,
        and clicking its track teaches it."""
        frames = self.copies_of_the_real_frame("frame", 4)
        self.open_console()
        session = self.browser.find_element(By.ID, "tracks-session")
        session.clear()
        session.send_keys("desk-camera")
        self.browser.find_element(By.ID, "tracks-file").send_keys("\n".join(frames[:3]))
        confirmed = WebDriverWait(self.browser, 60).until(
            lambda b: b.find_elements(By.CSS_SELECTOR, "#tracks-list li[data-state=confirmed]"))
        self.assertEqual(len(self.browser.find_elements(By.CSS_SELECTOR, "#tracks-list li")), 1)
        self.assertIn("frame 2", self.browser.find_element(By.ID, "tracks-caption").text)
        track_id = confirmed[0].get_attribute("data-track-id")
        self.assertGreater(self.scene_pixels("tracks-labels", "a > 0"), 100)
        self.assertGreater(self.scene_pixels("tracks-view", "r > 200 && g > 170 && b < 90"), 50)
        row = self.wait.until(lambda b: b.find_elements(
            By.CSS_SELECTOR, f"#sightings tr[data-track-id='{track_id}']"))
        self.assertIn("desk-camera", row[0].get_attribute("textContent"))
        # Clicking the track teaches it; the next frame says so, and so
        # does the sightings table.
        taught = self.teach_track(confirmed[0], "tracked mug")
        self.assertTrue(1 <= len(taught) <= 3, taught)  # of the track's 3 views
        self.assertTrue(all(i["event"] == "correct" for i in taught))
        # Each view's provenance says where it was seen, in the CLI's
        # listing and in the console's instance table.
        self.assertEqual({(i["track"]["robot_id"], i["track"]["session"],
                           str(i["track"]["track_id"])) for i in taught},
                         {("console", "desk-camera", track_id)})
        # The console's frames are stamped when they arrive: distinct times
        # of this run.
        stamps = [i["track"]["stamp"] for i in taught]
        self.assertEqual(len(set(stamps)), len(stamps), taught)
        self.assertTrue(all(abs(s - time.time()) < 600 for s in stamps), taught)
        self.wait.until(lambda b: f"track #{track_id} of console's desk-camera" in
                        b.find_element(By.ID, "instances").text)
        self.browser.find_element(By.ID, "tracks-file").send_keys(frames[3])
        self.wait.until(lambda b: b.find_elements(
            By.CSS_SELECTOR, f"#tracks-list li[data-track-id='{track_id}']"
            "[data-label='tracked mug']"))
        self.wait.until(lambda b: b.find_elements(
            By.CSS_SELECTOR, "#sightings tr[data-label='tracked mug']"))
        if SCREENSHOT:  # the README's picture of the tracks panel
            panel = self.browser.find_element(By.ID, "tracks-panel")
            panel.screenshot(os.path.join(os.path.dirname(SCREENSHOT), "console_tracks.png"))
        where = self.server.cli_json("where", "tracked mug")["sightings"]
        self.assertEqual([(s["session"], str(s["track_id"])) for s in where],
                         [("desk-camera", track_id)])

    def test_9c_a_robots_live_session_is_watched_and_its_track_taught(self):
        """Issue 43 §4: another robot's session (its frames from the CLI, as
        arm-7) is in the watch list; watched, its next frame is drawn with
        its track, and clicking the track teaches it from the console."""
        frames = self.copies_of_the_real_frame("watched", 3)
        self.server.cli("track", "--session", "kitchen-cam", "--robot", "arm-7", *frames[:2])
        listed = self.server.cli_json("sessions", "--of", "arm-7")["sessions"]
        self.assertEqual([(s["session"], s["frames"]) for s in listed], [("kitchen-cam", 2)])
        self.open_console()
        value = json.dumps(["arm-7", "kitchen-cam"], separators=(",", ":"))
        self.wait.until(lambda b: b.find_elements(
            By.CSS_SELECTOR, f"#tracks-watch option[value='{value}']"))
        Select(self.browser.find_element(By.ID, "tracks-watch")).select_by_value(value)
        self.wait.until(lambda b: "waiting for its next frame" in
                        b.find_element(By.ID, "tracks-caption").text)
        self.server.cli("track", "--session", "kitchen-cam", "--robot", "arm-7", frames[2])
        confirmed = WebDriverWait(self.browser, 30).until(
            lambda b: b.find_elements(By.CSS_SELECTOR, "#tracks-list li[data-state=confirmed]"))
        self.assertIn("arm-7's camera", self.browser.find_element(By.ID, "tracks-caption").text)
        self.assertIn("frame 2", self.browser.find_element(By.ID, "tracks-caption").text)
        self.assertGreater(self.scene_pixels("tracks-view", "r > 200 && g > 170 && b < 90"), 50)
        track_id = confirmed[0].get_attribute("data-track-id")
        taught = self.teach_track(confirmed[0], "watched mug")
        self.assertTrue(1 <= len(taught) <= 3, taught)
        self.assertEqual({(i["robot_id"], i["track"]["robot_id"], i["track"]["session"],
                           str(i["track"]["track_id"])) for i in taught},
                         {("console", "arm-7", "kitchen-cam", track_id)})

    def test_8_screenshot(self):
        if not SCREENSHOT:
            self.skipTest("OBJMEM_CONSOLE_SCREENSHOT is not set")
        self.open_console()
        self.upload(os.path.join(DATA, "cocacola", "cocacola_1.pcd"))
        self.wait.until(expected_conditions.visibility_of_element_located(
            (By.ID, "recognize-result")))
        time.sleep(LIVE_WAIT)
        self.browser.save_screenshot(SCREENSHOT)
        # The picture is the whole window, and shows the page: the console's
        # dark background, and the recognition's answer in its green.
        import matplotlib.image
        picture = matplotlib.image.imread(SCREENSHOT)
        self.assertEqual(picture.shape[:2], tuple(self.browser.execute_script(
            "return [window.innerHeight, window.innerWidth];")))
        pixels = (picture[:, :, :3] * 255).round().astype(int).reshape(-1, 3)
        self.assertGreater(len({tuple(p) for p in pixels[::97]}), 50)
        self.assertIn("cocacola", self.browser.find_element(By.ID, "recognize-result").text)


LIVE_WAIT = 3.5  # one refresh of the live panel


ATTACK_PAGE = """<!DOCTYPE html>
<html><body>
<iframe name="sink" id="sink"></iframe>
<form id="form" method="POST" target="sink" enctype="text/plain"></form>
<script type="text/plain" id="pcd">%(pcd)s</script>
<script>
// A page of another origin that the operator happens to open.
const target = new URLSearchParams(location.search).get('target');
const pcd = document.getElementById('pcd').textContent;
window.results = {};
async function run() {
  for (const [name, body] of [['text', pcd], ['blob', new Blob([pcd])]]) {
    try {
      await fetch(`${target}/v1/teach?label=evil-${name}`,
                  {method: 'POST', mode: 'no-cors', body});
      window.results[name] = 'sent';
    } catch (error) {
      window.results[name] = String(error);
    }
  }
  await new Promise((resolve) => {
    const request = new XMLHttpRequest();
    request.open('DELETE', `${target}/v1/categories/cup`);
    request.onloadend = () => { window.results.xhr = request.status; resolve(); };
    request.send();
  });
  const form = document.getElementById('form');
  form.action = `${target}/v1/teach?label=evil-form`;
  const field = document.createElement('input');
  field.name = 'view';
  field.value = pcd;
  form.append(field);
  document.getElementById('sink').addEventListener('load', () => {
    window.results.form = 'answered';
  });
  form.submit();
}
run();
</script></body></html>
"""


class CrossSiteTest(BrowserTest):
    """Issue 23 §1: a page served from another origin (a second local HTTP
    server on another port) tries what a browser lets any page send: no-cors
    fetch POSTs of a PCD, an HTML form POST and an XHR DELETE. Nothing is
    stored and nothing is deleted (checked over gRPC)."""

    def test_a_foreign_page_can_neither_teach_nor_delete(self):
        import http.server
        import threading
        folder = os.path.join(self.dir.name, "attacker")
        os.makedirs(folder, exist_ok=True)
        box = os.path.join(self.dir.name, "attack_box.pcd")
        red_box_pcd(box, seed=3)
        with open(box) as text, open(os.path.join(folder, "attack.html"), "w") as page:
            page.write(ATTACK_PAGE % {"pcd": text.read()})
        handler = lambda *a: http.server.SimpleHTTPRequestHandler(*a, directory=folder)
        attacker = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
        threading.Thread(target=attacker.serve_forever, daemon=True).start()
        try:
            before = self.server.cli_json("categories")["categories"]
            target = self.server.url.rstrip("/")
            self.browser.get(f"http://127.0.0.1:{attacker.server_port}/attack.html"
                             f"?target={target}")
            results = WebDriverWait(self.browser, 30).until(lambda b: b.execute_script(
                "const r = window.results;"
                "return r && r.xhr !== undefined && r.form ? r : null;"))
            self.assertEqual(results["text"], "sent")  # the browser sent them
            self.assertEqual(results["blob"], "sent")
            self.assertEqual(results["xhr"], 0)  # its preflight got no CORS
            after = self.server.cli_json("categories")["categories"]
            self.assertEqual(after, before)
            self.assertFalse([c for c in after if c["name"].startswith("evil")])
            self.assertIn("cup", [c["name"] for c in after])
        finally:
            attacker.shutdown()
            attacker.server_close()

    def test_a_rebound_name_is_refused(self):
        import http.client
        for path in ("/", "/v1/info", "/metrics", "/v1/categories/cup"):
            connection = http.client.HTTPConnection("127.0.0.1", self.server.http_port,
                                                    timeout=10)
            method = "DELETE" if path.startswith("/v1/categories") else "GET"
            connection.request(method, path, headers={
                "Host": f"evil.example:{self.server.http_port}",
                "Origin": f"http://evil.example:{self.server.http_port}"})
            answer = connection.getresponse()
            body = json.loads(answer.read())
            self.assertEqual(answer.status, 421, path)
            self.assertIn("header Host", body["error"]["message"])
            connection.close()
        names = [c["name"] for c in self.server.cli_json("categories")["categories"]]
        self.assertIn("cup", names)


class ReviewConsoleTest(BrowserTest):
    """Issue 45 §4: the review page, one entry at a time, answered by click
    and by key; checked through gRPC."""

    RED, GREEN, BLUE = (220, 30, 30), (30, 200, 40), (30, 40, 220)

    def box(self, name, seed, colours):
        path = os.path.join(self.dir.name, name + ".pcd")
        coloured_box_pcd(path, seed, colours)
        return path

    def shown_entry(self):
        return self.browser.find_element(By.ID, "review-answer").get_attribute("data-entry")

    def test_review_confirm_skip_and_correct(self):
        for name, colour in (("red box", self.RED), ("green box", self.GREEN),
                             ("blue box", self.BLUE)):
            self.server.cli("teach", "--label", name,
                            self.box(name.replace(" ", "_"), 1, [(colour, 1)]))
        # Four mixtures: each nearest one box, its rival another; four
        # questions for the queue.
        mixes = [self.box(f"mix_{i}", 10 + i, colours) for i, colours in enumerate((
            [(self.RED, 7), (self.GREEN, 3)], [(self.RED, 3), (self.GREEN, 7)],
            [(self.RED, 7), (self.BLUE, 3)], [(self.GREEN, 3), (self.BLUE, 7)]))]
        self.server.cli("recognize", *mixes)
        deadline = time.time() + 20
        pending = []
        while time.time() < deadline and len(pending) < 4:
            pending = self.server.cli_json("review", "list")["entries"]
            time.sleep(0.1)
        self.assertEqual(len(pending), 4)
        self.browser.get(self.server.url)
        # The entry's panel shows once the entry is loaded into it.
        self.wait.until(lambda b: b.find_element(By.ID, "review-entry").is_displayed())
        self.assertTrue(self.shown_entry())
        self.assertIn("4 waiting", self.browser.find_element(By.ID, "review-count").text)
        # The most useful first, with its view drawn and its neighbours.
        first = self.shown_entry()
        self.assertEqual(int(first), pending[0]["entry_id"])
        self.assertEqual(self.browser.find_element(By.ID, "review-answer").text,
                         pending[0]["label"])
        self.assertEqual(len(self.browser.find_elements(By.CSS_SELECTOR,
                                                        "#review-neighbours li")), 5)
        lit = lit_pixels(self.browser, "review-view")
        self.assertGreater(lit, 100)

        # Key c confirms: its view taught under the answer, by the console.
        before = self.server.cli_json("instances", "--category", pending[0]["label"])
        webdriver.ActionChains(self.browser).send_keys("c").perform()
        self.wait.until(lambda b: "taught as instance" in b.find_element(By.ID, "message").text)
        after = self.server.cli_json("instances", "--category", pending[0]["label"])
        added = [i for i in after["instances"]
                 if i["instance_id"] not in {j["instance_id"] for j in before["instances"]}]
        self.assertEqual(len(added), 1)
        self.assertEqual(added[0]["event"], "correct")
        self.assertEqual(added[0]["robot_id"], "console")
        # The next entry comes; Skip teaches nothing.
        self.wait.until(lambda b: self.shown_entry() not in ("", first))
        second = self.shown_entry()
        count = self.server.cli_json("info")["instance_count"]
        self.browser.find_element(By.ID, "review-skip").click()
        self.wait.until(lambda b: f"Skipped entry {second}" in
                        b.find_element(By.ID, "message").text)
        self.assertEqual(self.server.cli_json("info")["instance_count"], count)
        # Correct to a category of the reviewer's choosing.
        self.wait.until(lambda b: self.shown_entry() not in ("", first, second))
        third = self.shown_entry()
        self.browser.find_element(By.ID, "review-label").send_keys("mixed box")
        self.browser.find_element(By.ID, "review-correct").click()
        self.wait.until(lambda b: "taught as instance" in b.find_element(By.ID, "message").text)
        categories = {c["name"]: c["instance_count"]
                      for c in self.server.cli_json("categories")["categories"]}
        self.assertEqual(categories.get("mixed box"), 1)
        answered = self.server.cli_json("review", "list", "--answered")["entries"]
        self.assertEqual([(str(e["entry_id"]), e["action"]) for e in answered],
                         [(third, "correct"), (second, "skip"), (first, "confirm")])
        self.assertEqual(answered[0]["answered_label"], "mixed box")
        self.assertEqual({e["answered_robot_id"] for e in answered}, {"console"})
        self.wait.until(lambda b: "1 waiting" in b.find_element(By.ID, "review-count").text)


class ConsoleWithTokensTest(BrowserTest):
    FLAGS = ("--auth", "on")

    @classmethod
    def make_tokens(cls, data):
        return {role: run(SERVER, "token", "add", "--data-dir", data, "--robot", robot,
                          "--role", role).stdout.strip()
                for robot, role in (("camera-1", "reader"), ("operator", "admin"))}

    def sign_in(self, token):
        self.browser.get(self.server.url)
        form = self.wait.until(expected_conditions.visibility_of_element_located(
            (By.ID, "token-form")))
        form.find_element(By.ID, "token-input").send_keys(token)
        form.find_element(By.ID, "token-save").click()
        self.wait.until(lambda b: b.find_elements(By.CSS_SELECTOR, "#instances tr"))

    def delete_first_row(self):
        row = self.browser.find_element(By.CSS_SELECTOR, "#instances tr")
        instance_id = int(row.get_attribute("data-id"))
        button = row.find_element(By.CSS_SELECTOR, "button.delete")
        button.click()  # arms it
        button.click()  # deletes
        return instance_id

    def stored_ids(self):
        listing = self.server.cli_json("instances", token=self.admin)
        return {i["instance_id"] for i in listing["instances"]}

    def test_a_reader_cannot_delete_an_admin_can(self):
        self.sign_in(self.tokens["reader"])
        refused = self.delete_first_row()
        message = self.wait.until(expected_conditions.visibility_of_element_located(
            (By.ID, "message")))
        self.assertIn("PERMISSION_DENIED", message.text)
        self.assertIn("needs admin", message.text)
        self.assertIn(refused, self.stored_ids())
        # The token lives in this tab's session only; forget it, use the
        # admin's.
        self.browser.find_element(By.ID, "token-forget").click()
        self.sign_in(self.tokens["admin"])
        deleted = self.delete_first_row()
        self.wait.until(lambda b: "Deleted" in b.find_element(By.ID, "message").text)
        self.assertNotIn(deleted, self.stored_ids())
        self.assertEqual(self.browser.execute_script("return localStorage.length"), 0)

    def test_only_an_admin_sees_the_tokens_and_manages_them(self):
        self.browser.get(self.server.url)
        self.browser.execute_script("sessionStorage.clear()")  # another test's
        self.sign_in(self.tokens["reader"])
        self.assertFalse(self.browser.find_element(By.ID, "tokens-panel").is_displayed())
        self.assertFalse(self.browser.find_element(By.ID, "audit-panel").is_displayed())
        self.browser.find_element(By.ID, "token-forget").click()
        self.sign_in(self.tokens["admin"])
        panel = self.wait.until(expected_conditions.visibility_of_element_located(
            (By.ID, "tokens-panel")))
        robots = [r.get_attribute("data-robot")
                  for r in panel.find_elements(By.CSS_SELECTOR, "#tokens tr")]
        self.assertEqual(sorted(robots), ["camera-1", "operator"])
        self.assertNotIn(self.tokens["reader"][7:], panel.text)
        # A new teacher's token: its secret shown once, and it works.
        panel.find_element(By.ID, "tokens-robot").send_keys("arm-3")
        panel.find_element(By.ID, "tokens-add").click()
        secret = self.wait.until(expected_conditions.visibility_of_element_located(
            (By.ID, "tokens-secret"))).text
        self.assertTrue(secret.startswith("objmem_"), secret)
        self.wait.until(lambda b: b.find_elements(By.CSS_SELECTOR, '#tokens tr[data-robot="arm-3"]'))
        self.server.cli("teach", "--label", "cup", os.path.join(DATA, "cup", "cup_0.pcd"),
                        token=secret)
        listed = self.server.cli_json("token", "list", token=self.admin)["tokens"]
        self.assertIn(("arm-3", "teacher"), [(t["robot_id"], t["role"]) for t in listed])
        self.assertNotIn("max_calls_per_second", [t for t in listed if t["robot_id"] == "arm-3"][0])
        # A token with its own limits, from the same form: listed in its row.
        panel.find_element(By.ID, "tokens-robot").send_keys("arm-4")
        panel.find_element(By.ID, "tokens-in-flight").send_keys("3")
        panel.find_element(By.ID, "tokens-rate").send_keys("2.5")
        panel.find_element(By.ID, "tokens-add").click()
        limited = self.wait.until(lambda b: b.find_elements(
            By.CSS_SELECTOR, '#tokens tr[data-robot="arm-4"]'))[0]
        cells = [c.text for c in limited.find_elements(By.TAG_NAME, "td")]
        self.assertEqual(cells[5:7], ["3", "2.5"], cells)
        listed = self.server.cli_json("token", "list", token=self.admin)["tokens"]
        arm4 = [t for t in listed if t["robot_id"] == "arm-4"][0]
        self.assertEqual((arm4["max_calls_in_flight"], arm4["max_calls_per_second"]), (3, 2.5))
        arm3_row = self.browser.find_element(By.CSS_SELECTOR, '#tokens tr[data-robot="arm-3"]')
        self.assertEqual([c.text for c in arm3_row.find_elements(By.TAG_NAME, "td")][5:7],
                         ["server's", "server's"])
        self.assertEqual(panel.find_element(By.ID, "tokens-rate").get_attribute("value"), "")
        # Revoked with two clicks: the secret is refused from then on.
        row = self.browser.find_element(By.CSS_SELECTOR, '#tokens tr[data-robot="arm-3"]')
        button = row.find_element(By.CSS_SELECTOR, "button.revoke")
        button.click()  # arms it
        button.click()  # revokes
        self.wait.until(lambda b: "Revoked 1 token(s) of arm-3" in
                        b.find_element(By.ID, "message").text)
        self.assertFalse(self.browser.find_elements(
            By.CSS_SELECTOR, '#tokens tr[data-robot="arm-3"]'))
        refused = subprocess.run(
            [CLI, "info", "--server", self.server.address, "--token", secret,
             "--timeout", "2"], capture_output=True, text=True)
        self.assertNotEqual(refused.returncode, 0)
        self.assertIn("UNAUTHENTICATED", refused.stderr)
        # The audit trail: the token made, its teach and its revocation,
        # newest first, each with the robot and token it came with.
        audit = self.browser.find_element(By.ID, "audit-panel")
        self.assertTrue(audit.is_displayed())
        audit.find_element(By.ID, "audit-show").click()
        self.wait.until(lambda b: b.find_elements(
            By.CSS_SELECTOR, '#audit tr[data-action="revoke-token"]'))
        actions = [r.get_attribute("data-action")
                   for r in audit.find_elements(By.CSS_SELECTOR, "#audit tr")]
        self.assertEqual(actions[:4], ["revoke-token", "add-token", "teach", "add-token"])
        teach = audit.find_elements(By.CSS_SELECTOR, "#audit tr")[2]
        self.assertIn("arm-3", teach.text)
        self.assertIn("cup", teach.text)
        self.assertNotIn(secret[7:], audit.text)
        audit.find_element(By.ID, "audit-robot").send_keys("arm-3")
        audit.find_element(By.ID, "audit-show").click()
        self.wait.until(lambda b: [r.get_attribute("data-action") for r in
                                   b.find_elements(By.CSS_SELECTOR, "#audit tr")] == ["teach"])


if __name__ == "__main__":
    if MISSING:
        print(f"SKIPPED: {MISSING}")
        if os.environ.get("OBJMEM_REQUIRE_BROWSER") == "1":
            print("OBJMEM_REQUIRE_BROWSER=1: the browser is required here", file=sys.stderr)
            sys.exit(1)
        sys.exit(SKIP)
    unittest.main(verbosity=2)
