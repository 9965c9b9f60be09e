"""Issue 13 §4: the ROS bridge node against a real ROS master (rosmaster
--core on a free loopback port), a real objmem-server and the sample views
published as sensor_msgs/PointCloud2. What the bridge stored is checked over
gRPC (the Python client), not through the bridge.

Exits 77 (SKIPPED in ctest) when ROS (ros-core, python3-rospy,
python3-sensor-msgs) is missing, unless OBJMEM_REQUIRE_ROS=1 (CI).
"""

import json
import math
import os
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
import unittest
import xmlrpc.client

SERVER = os.environ["OBJMEM_SERVER_BINARY"]
BRIDGE = os.environ["OBJMEM_BRIDGE"]  # the launcher: build/client/ros/objmem-bridge
ROS_PACKAGE = os.environ["OBJMEM_ROS_PACKAGE"]  # build/client/ros, for roslaunch
DATA = os.environ["OBJMEM_TEST_DATA_DIR"]
DATASET = os.environ.get("OBJMEM_DATASET", os.environ["OBJMEM_RESTAURANT_DIR"])

try:
    import rospy
    from sensor_msgs.msg import PointCloud2, PointField
    from std_msgs.msg import String
    from visualization_msgs.msg import MarkerArray
    MISSING = None if os.access("/usr/bin/rosmaster", os.X_OK) else \
        "/usr/bin/rosmaster is missing (Debian package ros-core)"
except ImportError as error:
    MISSING = f"ROS 1 for Python is not installed ({error})"

from objmem import MemoryClient


def free_port():
    """A port for rosmaster, which cannot report one it chose itself: free
    when asked, so Processes retries when another process took it first."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def read_pcd(path):
    """A binary PCD with fields x y z rgb (4 bytes each): its point bytes."""
    with open(path, "rb") as f:
        blob = f.read()
    header, data = blob.split(b"DATA binary\n", 1)
    fields = dict(line.split(b" ", 1) for line in header.split(b"\n") if b" " in line)
    assert fields[b"FIELDS"].split() == [b"x", b"y", b"z", b"rgb"], fields[b"FIELDS"]
    points = int(fields[b"POINTS"])
    return [struct.unpack_from("<fffI", data, 16 * i) for i in range(points)]


def cloud_message(points, frame="camera", stamp=None, big_endian=False, height=1, drop=None):
    """points as a PointCloud2 (x y z rgb, FLOAT32 and UINT32); `drop` names
    a field to leave out."""
    order = ">" if big_endian else "<"
    message = PointCloud2()
    message.header.frame_id = frame
    message.header.stamp = stamp or rospy.Time.now()
    message.height = height
    message.width = len(points) // height
    message.fields = [PointField(name=n, offset=o, datatype=d, count=1)
                      for n, o, d in (("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("rgb", 12, 6))
                      if n != drop]
    message.is_bigendian = big_endian
    message.point_step = 16
    message.row_step = 16 * message.width
    message.data = b"".join(struct.pack(order + "fffI", *p) for p in points[:message.width * height])
    message.is_dense = False
    return message


def sample(category, index):
    return read_pcd(os.path.join(DATA, category, f"{category}_{index}.pcd"))


def restaurant(category, index):
    return read_pcd(os.path.join(DATASET, category, f"{category}_{index}.pcd"))


class Processes:
    """rosmaster, objmem-server and the bridge, each on a free loopback port
    (the server's chosen by the OS: port 0 and --port-file)."""

    def __init__(self, folder):
        self.folder = folder
        self.logs = []
        self.environment = dict(os.environ, ROS_HOSTNAME="127.0.0.1", ROS_HOME=folder,
                                ROS_LOG_DIR=os.path.join(folder, "log"))
        self.server = None
        self.grpc_port = 0
        self.start_server()
        for attempt in range(5):
            self.ros_port = free_port()
            self.environment["ROS_MASTER_URI"] = f"http://127.0.0.1:{self.ros_port}"
            os.environ.update(self.environment)
            self.master = self.spawn(["/usr/bin/rosmaster", "--core", "-p",
                                      str(self.ros_port)], "master")
            if self.wait_for_master():
                break
            self.master.kill()  # the port was taken meanwhile: another
            self.master.wait(timeout=20)
        else:
            raise AssertionError("rosmaster never answered")
        # The bridge as a user starts it: one command, no PYTHONPATH.
        self.bridge = self.spawn([BRIDGE, "__name:=bridge",
                                  f"_server:=127.0.0.1:{self.grpc_port}", "_top_k:=3",
                                  "_deadline_ms:=3000", "_fixed_frame:=map",
                                  "_tf_timeout_ms:=1000"], "bridge", self.user_environment())
        self.launched = None

    def user_environment(self):
        environment = dict(self.environment)
        environment.pop("PYTHONPATH", None)
        return environment

    def launch(self, *arguments):
        """roslaunch objmem objmem_bridge.launch ARGUMENTS, from the build
        folder as a ROS package, with no PYTHONPATH."""
        environment = self.user_environment()
        environment["ROS_PACKAGE_PATH"] = ROS_PACKAGE
        self.launched = self.spawn(["/usr/bin/roslaunch", "objmem", "objmem_bridge.launch",
                                    *arguments], "roslaunch", environment)

    def wait_for_master(self):
        """rospy gives up on a master that does not answer yet (a node's
        private parameters are set at once): wait for it first."""
        master = xmlrpc.client.ServerProxy(self.environment["ROS_MASTER_URI"])
        deadline = time.monotonic() + 60
        while True:
            try:
                master.getPid("/bridge_test")
                return True
            except OSError:
                if self.master.poll() is not None or time.monotonic() > deadline:
                    return False
                time.sleep(0.1)

    def spawn(self, command, name, environment=None):
        log = open(os.path.join(self.folder, name + ".log"), "a")
        self.logs.append(log)
        return subprocess.Popen(command, env=environment or self.environment,
                                stdout=log, stderr=log)

    def start_server(self):
        """The first start takes a port from the OS; a restart takes it again."""
        port_file = os.path.join(self.folder, "port")
        if os.path.exists(port_file):
            os.remove(port_file)
        self.server = self.spawn([SERVER, "--listen", f"127.0.0.1:{self.grpc_port}",
                                  "--port-file", port_file,
                                  "--data-dir", os.path.join(self.folder, "data")], "server")
        deadline = time.monotonic() + 60
        while not (os.path.exists(port_file) and open(port_file).read().strip()):
            if self.server.poll() is not None or time.monotonic() > deadline:
                raise AssertionError("objmem-server did not start")
            time.sleep(0.01)
        self.grpc_port = int(open(port_file).read().strip())

    def kill_server(self):
        self.server.kill()
        self.server.wait(timeout=20)

    def stop(self):
        processes = [p for p in (self.launched, self.bridge, self.server, self.master) if p]
        for process in processes:
            process.terminate()
        for process in processes:
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()
        for log in self.logs:
            log.close()


class Inbox:
    """What a topic received, to wait on."""

    def __init__(self, topic, kind):
        self.messages = []
        self.condition = threading.Condition()
        self.subscriber = rospy.Subscriber(topic, kind, self.receive, queue_size=100)

    def receive(self, message):
        with self.condition:
            self.messages.append(message)
            self.condition.notify_all()

    def wait_for(self, predicate, timeout=20.0):
        deadline = time.monotonic() + timeout
        with self.condition:
            while True:
                for message in self.messages:
                    if predicate(message):
                        return message
                left = deadline - time.monotonic()
                if left <= 0:
                    raise AssertionError("nothing arrived that matched in %.0f s" % timeout)
                self.condition.wait(left)


def as_json(message):
    return json.loads(message.data)


class BridgeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.TemporaryDirectory()
        cls.processes = Processes(cls.dir.name)
        try:
            cls.connect()
        except BaseException:
            cls.processes.stop()
            raise

    @classmethod
    def connect(cls):
        cls.grpc = MemoryClient(f"127.0.0.1:{cls.processes.grpc_port}", robot_id="checker")
        for _ in range(300):
            try:
                cls.grpc.info()
                break
            except Exception:
                time.sleep(0.1)
        rospy.init_node("bridge_test", anonymous=True, disable_signals=True)
        cls.clouds = rospy.Publisher("objmem/cloud", PointCloud2, queue_size=10)
        cls.labels = rospy.Publisher("objmem/label", String, queue_size=10)
        cls.recognitions = Inbox("objmem/recognition", String)
        cls.errors = Inbox("objmem/errors", String)
        cls.markers = Inbox("objmem/markers", MarkerArray)
        cls.scenes_published = rospy.Publisher("objmem/scene", PointCloud2, queue_size=2)
        cls.scene_objects = Inbox("objmem/scene_objects", String)
        cls.scene_markers = Inbox("objmem/scene_markers", MarkerArray)
        cls.frames_published = rospy.Publisher("objmem/track", PointCloud2, queue_size=2)
        cls.tracks = Inbox("objmem/tracks", String)
        cls.track_markers = Inbox("objmem/track_markers", MarkerArray)
        deadline = time.monotonic() + 60
        while min(cls.clouds.get_num_connections(), cls.labels.get_num_connections(),
                  cls.scenes_published.get_num_connections(),
                  cls.frames_published.get_num_connections(),
                  cls.tracks.subscriber.get_num_connections(),
                  cls.scene_objects.subscriber.get_num_connections(),
                  cls.recognitions.subscriber.get_num_connections(),
                  cls.errors.subscriber.get_num_connections()) == 0:
            if time.monotonic() > deadline:
                raise AssertionError("the bridge never connected:\n" + cls.bridge_log())
            time.sleep(0.1)

    @classmethod
    def bridge_log(cls):
        """The bridge's log, last 3,000 characters: what a failed wait shows."""
        with open(os.path.join(cls.dir.name, "bridge.log")) as log:
            return log.read()[-3000:]

    @classmethod
    def tearDownClass(cls):
        rospy.signal_shutdown("done")
        cls.grpc.close()
        cls.processes.stop()
        cls.dir.cleanup()

    def recognize(self, points, **options):
        """Publishes a view, returns the bridge's answer for it (by stamp)."""
        stamp = rospy.Time.now() + rospy.Duration(0, len(self.recognitions.messages) + 1)
        message = cloud_message(points, stamp=stamp, **options)
        self.clouds.publish(message)
        return as_json(self.recognitions.wait_for(
            lambda m: as_json(m)["stamp"] == {"secs": stamp.secs, "nsecs": stamp.nsecs}))

    def teach(self, points, label):
        before = self.grpc.info().instance_count
        self.recognize(points)  # the bridge's last cloud is now this one
        self.labels.publish(String(data=json.dumps({"label": label})))
        deadline = time.monotonic() + 20
        while self.grpc.info().instance_count == before:
            self.assertLess(time.monotonic(), deadline, "the teach never arrived")
            time.sleep(0.05)

    def test_1_taught_through_ros_then_recognized_with_stamp_and_frame(self):
        if not os.path.isdir(DATASET):
            if os.environ.get("OBJMEM_REQUIRE_DATASET") == "1":
                self.fail(f"the restaurant dataset is missing at {DATASET}")
            self.skipTest(f"the restaurant dataset is missing at {DATASET}")
        categories = ("cup", "plate", "juice")
        for category in categories:
            for view in range(3):
                self.teach(restaurant(category, view), category)
        self.assertEqual(self.grpc.categories(), {c: 3 for c in categories})
        for category in categories:
            answer = self.recognize(restaurant(category, 3), frame="gripper_camera")
            self.assertEqual(answer["label"], category)
            self.assertTrue(answer["known"])
            self.assertEqual(answer["frame_id"], "gripper_camera")
            self.assertEqual(len(answer["neighbours"]), 3)
            self.assertTrue(answer["recognition_id"])
        marker = self.markers.wait_for(
            lambda m: m.markers and m.markers[0].text == "juice"
            and m.markers[0].header.frame_id == "gripper_camera")
        self.assertEqual(marker.markers[0].header.frame_id, "gripper_camera")
        # At the cloud's centroid (its finite points' mean).
        finite = [p[:3] for p in restaurant("juice", 3) if all(map(math.isfinite, p[:3]))]
        where = marker.markers[0].pose.position
        for got, axis in zip((where.x, where.y, where.z), zip(*finite)):
            self.assertAlmostEqual(got, sum(axis) / len(axis), places=4)

    def test_2_a_correction_by_recognition_id_stores_a_correct_instance(self):
        answer = self.recognize(sample("pepsi", 0))
        self.labels.publish(String(data=json.dumps(
            {"recognition_id": answer["recognition_id"], "label": "pepsi"})))
        deadline = time.monotonic() + 20
        while "pepsi" not in self.grpc.categories():
            self.assertLess(time.monotonic(), deadline, "the correction never arrived")
            time.sleep(0.05)
        listing = self.grpc.list_instances("pepsi")
        self.assertEqual([i.event for i in listing.instances], [2])  # LEARNING_EVENT_CORRECT
        self.assertEqual(listing.instances[0].robot_id, "bridge")

    def test_3_a_cloud_without_x_is_an_error_and_the_node_goes_on(self):
        stamp = rospy.Time.now()
        self.clouds.publish(cloud_message(sample("cup", 1), stamp=stamp, drop="x"))
        try:
            error = as_json(self.errors.wait_for(
                lambda m: as_json(m).get("stamp") == {"secs": stamp.secs, "nsecs": stamp.nsecs}))
        except AssertionError as missing:  # seen twice under a loaded CI: say what the node did
            raise AssertionError("%s; errors seen: %s; the bridge's log:\n%s" % (
                missing, [m.data for m in self.errors.messages], self.bridge_log()))
        self.assertEqual(error["code"], "INVALID_ARGUMENT")
        self.assertIn("no field 'x'", error["message"])
        self.labels.publish(String(data="not json"))
        self.errors.wait_for(lambda m: as_json(m)["action"] == "label")
        self.assertEqual(self.recognize(sample("cup", 1))["label"], "cup")

    def test_4_organized_and_big_endian_clouds_match_their_packed_form(self):
        points = sample("fork", 1)
        nan = struct.unpack("<f", b"\x00\x00\xc0\x7f")[0]
        padded = points + [(nan, nan, nan, 0)] * (-len(points) % 4)
        packed = self.recognize(points)
        organized = self.recognize(padded, height=4)
        big_endian = self.recognize(points, big_endian=True)
        for other in (organized, big_endian):
            self.assertEqual(other["label"], packed["label"])
            self.assertAlmostEqual(other["distance"], packed["distance"], delta=1e-6)

    @staticmethod
    def table_frame():
        """A table (a 4 mm grid 0.4 m below the sensor, camera axes: y
        down) with the sample cup and can standing on it, 0.25 m apart."""
        grey = (128 << 16) | (128 << 8) | 128
        frame = [(-0.4 + 0.004 * i, 0.4, 0.6 + 0.004 * j, grey)
                 for i in range(201) for j in range(151)]
        for view, left in ((sample("cup", 1), -0.15), (sample("cocacola", 0), 0.1)):
            low = min(p[2] for p in view)
            middle = sum(p[1] for p in view) / len(view)
            frame += [(left + x, 0.4 - (z - low) - 0.002, 0.85 + y - middle, rgb)
                      for x, y, z, rgb in view]
        return frame

    def test_4a_a_scene_gives_each_object_its_box_label_and_the_table(self):
        """A whole frame on objmem/scene (table_frame)."""
        self.teach(sample("cup", 0), "cup")
        frame = self.table_frame()
        stamp = rospy.Time.now()
        self.scenes_published.publish(cloud_message(frame, frame="head_camera", stamp=stamp))
        answer = as_json(self.scene_objects.wait_for(
            lambda m: as_json(m)["stamp"] == {"secs": stamp.secs, "nsecs": stamp.nsecs},
            timeout=60))
        self.assertEqual(answer["frame_id"], "head_camera")
        self.assertIsNotNone(answer["plane"], answer["reason"])
        self.assertGreater(answer["plane"]["inlier_count"], 20_000)
        self.assertGreaterEqual(len(answer["plane"]["hull"]), 3)
        self.assertAlmostEqual(answer["plane"]["noise"]["band"], 0.1)
        self.assertTrue(answer["plane"]["noise"]["spread"])
        self.assertEqual(len(answer["objects"]), 2, answer["reason"])
        labels = sorted(o["label"] if o["known"] else "unknown" for o in answer["objects"])
        self.assertIn("cup", labels)
        for item in answer["objects"]:
            self.assertTrue(item["recognition_id"])
            self.assertEqual(len(item["pose"]["orientation"]), 4)
            self.assertGreater(min(item["box"]["extents"]), 0.01)
        markers = self.scene_markers.wait_for(
            lambda m: any(k.ns == "objmem_scene_boxes" for k in m.markers)
            and m.markers[-1].header.stamp == stamp)
        kinds = [(k.ns, k.type) for k in markers.markers]
        self.assertEqual(kinds.count(("objmem_scene_boxes", 1)), 2)  # CUBE
        self.assertEqual(kinds.count(("objmem_scene_labels", 9)), 2)  # TEXT_VIEW_FACING
        self.assertEqual(kinds.count(("objmem_scene_table", 4)), 1)  # LINE_STRIP
        self.assertTrue(all(k.header.frame_id == "head_camera" for k in markers.markers))
        self.assertIn("cup", [k.text for k in markers.markers])
        # A scene object's recognition id on objmem/label corrects it: its
        # segmented points become an instance.
        cup = next(o for o in answer["objects"] if o["label"] == "cup")
        self.labels.publish(String(data=json.dumps(
            {"recognition_id": cup["recognition_id"], "label": "scene cup"})))
        deadline = time.monotonic() + 20
        while "scene cup" not in self.grpc.categories():
            self.assertLess(time.monotonic(), deadline, "the correction never arrived")
            time.sleep(0.05)
        listing = self.grpc.list_instances("scene cup")
        self.assertEqual(listing.instances[0].point_count, cup["point_count"])

    def test_4b_tracks_keep_their_ids_in_tf_s_fixed_frame_and_a_track_is_taught(self):
        """Issue 43 §4: a camera moving 3 cm a frame along map's x, its
        pose published on tf at each frame's stamp, the table standing
        still: the bridge's one session keeps each object's track id, its
        geometry in map, and a track taught over objmem/label says its
        label from the next frame on."""
        import tf2_ros
        from geometry_msgs.msg import TransformStamped
        self.teach(sample("cup", 0), "cup")
        broadcaster = tf2_ros.TransformBroadcaster()
        deadline = time.monotonic() + 30
        while broadcaster.pub_tf.get_num_connections() == 0:
            self.assertLess(time.monotonic(), deadline, "the bridge never listened to tf")
            time.sleep(0.1)
        frame = self.table_frame()
        start = rospy.Time.now()

        def track(k, camera="track_camera"):
            stamp = start + rospy.Duration(0, 100_000_000 * (k + 1))
            shift = 0.03 * k
            pose = TransformStamped()
            pose.header.stamp = stamp
            pose.header.frame_id = "map"
            pose.child_frame_id = "track_camera"
            pose.transform.translation.x = shift
            pose.transform.rotation.w = 1.0
            broadcaster.sendTransform(pose)
            time.sleep(0.05)
            self.frames_published.publish(cloud_message(
                [(x - shift, y, z, c) for x, y, z, c in frame], frame=camera, stamp=stamp))
            key = {"secs": stamp.secs, "nsecs": stamp.nsecs}
            if camera != "track_camera":
                return as_json(self.errors.wait_for(
                    lambda m: as_json(m).get("stamp") == key, timeout=60))
            return as_json(self.tracks.wait_for(
                lambda m: as_json(m)["stamp"] == key, timeout=60))

        answers = [track(k) for k in range(4)]
        ids = {o["track_id"] for o in answers[0]["objects"]}
        self.assertEqual(len(ids), 2, answers[0])
        self.assertTrue(answers[0]["session_opened"])
        self.assertEqual(answers[0]["session"], "bridge.objmem.track")
        for k, answer in enumerate(answers):
            self.assertEqual(answer["frame_id"], "map")
            self.assertEqual({o["track_id"] for o in answer["objects"]}, ids)
            self.assertEqual(answer["ended"], [])
            for item in answer["objects"]:
                self.assertEqual(item["track_state"], "confirmed" if k >= 2 else "tentative")
        for first in answers[0]["objects"]:
            last = next(o for o in answers[-1]["objects"] if o["track_id"] == first["track_id"])
            # Still in map, while the camera moved 9 cm.
            self.assertAlmostEqual(last["centroid"][0], first["centroid"][0], delta=0.01)
        markers = self.track_markers.wait_for(
            lambda m: m.markers and m.markers[-1].header.stamp == start + rospy.Duration(
                0, 400_000_000))
        boxes = {k.id for k in markers.markers if k.ns == "objmem_tracks" and k.type == 1}
        self.assertEqual(boxes, ids)
        self.assertTrue(all(k.header.frame_id == "map" for k in markers.markers))
        texts = [k.text for k in markers.markers if k.ns == "objmem_track_labels"]
        self.assertTrue(all(t.startswith("#") for t in texts), texts)
        # Teach the cup's track two views' worth; the next frame says it.
        cup = min(answers[-1]["objects"], key=lambda o: o["centroid"][0])  # the left one
        self.labels.publish(String(data=json.dumps(
            {"track_id": cup["track_id"], "label": "tracked cup", "views": 2})))
        deadline = time.monotonic() + 20
        while "tracked cup" not in self.grpc.categories():
            self.assertLess(time.monotonic(), deadline, "the track was never taught")
            time.sleep(0.05)
        self.assertIn(self.grpc.categories()["tracked cup"], (1, 2))
        after = track(4)
        taught = next(o for o in after["objects"] if o["track_id"] == cup["track_id"])
        self.assertEqual(taught["fused_label"], "tracked cup")
        # Where it was seen, in map, by this session.
        seen = self.grpc.find_objects("tracked cup")
        self.assertEqual([(s.track_id, s.frame, s.session) for s in seen],
                         [(cup["track_id"], "map", "bridge.objmem.track")])
        # A frame whose camera tf does not know is skipped, and said.
        error = track(5, camera="nowhere")
        self.assertEqual(error["action"], "track")
        self.assertIn("no transform map -> nowhere", error["message"])
        self.labels.publish(String(data=json.dumps({"track_id": "x", "label": "l"})))
        refused = as_json(self.errors.wait_for(
            lambda m: as_json(m)["action"] == "label"
            and 'track_id must be an integer, not "x"' in as_json(m)["message"]))
        self.assertIn('{"track_id": ..., "label": ..., "views": K}', refused["message"])

    def test_5_the_node_recovers_when_the_server_restarts(self):
        self.processes.kill_server()
        stamp = rospy.Time.now()
        self.clouds.publish(cloud_message(sample("cup", 1), stamp=stamp))
        error = as_json(self.errors.wait_for(
            lambda m: as_json(m).get("stamp") == {"secs": stamp.secs, "nsecs": stamp.nsecs}))
        self.assertIn(error["code"], ("UNAVAILABLE", "DEADLINE_EXCEEDED"))
        self.processes.start_server()
        deadline = time.monotonic() + 30
        while True:
            stamp = rospy.Time.now()
            self.clouds.publish(cloud_message(sample("cup", 1), stamp=stamp))
            try:
                answer = as_json(self.recognitions.wait_for(
                    lambda m: as_json(m)["stamp"] == {"secs": stamp.secs, "nsecs": stamp.nsecs},
                    timeout=2))
                break
            except AssertionError:
                self.assertLess(time.monotonic(), deadline, "the bridge never recovered")
        self.assertEqual(answer["label"], "cup")
        self.assertIsNone(self.processes.bridge.poll())  # the same node, never restarted

    def test_6_roslaunch_starts_the_bridge_with_every_parameter(self):
        """Issue 24 §2: the launch file, from the build folder as a ROS
        package, with no PYTHONPATH; the one-command node gives way to it."""
        self.processes.bridge.terminate()
        self.processes.bridge.wait(timeout=20)
        deadline = time.monotonic() + 30
        while max(self.clouds.get_num_connections(),  # the old node is gone
                  self.recognitions.subscriber.get_num_connections()) > 0:
            self.assertLess(time.monotonic(), deadline)
            time.sleep(0.1)
        self.processes.launch(f"server:=127.0.0.1:{self.processes.grpc_port}", "top_k:=2",
                              "robot_id:=launched", "deadline_ms:=4000", "queue_size:=1")
        # Both ways: its subscriptions, and ours to what it publishes (an
        # answer published before that connection is lost).
        while min(self.clouds.get_num_connections(), self.labels.get_num_connections(),
                  self.recognitions.subscriber.get_num_connections()) == 0:
            if time.monotonic() > deadline + 60:
                with open(os.path.join(self.dir.name, "roslaunch.log")) as log:
                    raise AssertionError("roslaunch's bridge never connected:\n" +
                                         log.read()[-3000:])
            time.sleep(0.1)
        master = xmlrpc.client.ServerProxy(self.processes.environment["ROS_MASTER_URI"])
        parameters = {name: master.getParam("/bridge_test", "/objmem_bridge/" + name)[2]
                      for name in ("server", "token", "tls_ca", "robot_id", "top_k",
                                   "deadline_ms", "queue_size")}
        self.assertEqual(parameters, {"server": f"127.0.0.1:{self.processes.grpc_port}",
                                      "token": "", "tls_ca": "", "robot_id": "launched",
                                      "top_k": 2, "deadline_ms": 4000, "queue_size": 1})
        self.teach(sample("fork", 0), "launched-fork")
        listing = self.grpc.list_instances("launched-fork")
        self.assertEqual([i.robot_id for i in listing.instances], ["launched"])
        answer = self.recognize(sample("fork", 0))
        self.assertEqual(answer["label"], "launched-fork")
        self.assertEqual(len(answer["neighbours"]), 2)

    def test_7_an_unreadable_tls_ca_stops_the_node_before_it_connects(self):
        """A CA that cannot be read is an error at start, naming the
        parameter and the path: never a plaintext connection instead."""
        missing = os.path.join(self.dir.name, "no-such-ca.pem")
        node = self.processes.spawn([BRIDGE, "__name:=bad_ca", f"_tls_ca:={missing}",
                                     f"_server:=127.0.0.1:{self.processes.grpc_port}"],
                                    "bad_ca", self.processes.user_environment())
        self.assertEqual(node.wait(timeout=30), 1)
        with open(os.path.join(self.dir.name, "bad_ca.log")) as log:
            self.assertIn("~tls_ca %s cannot be read" % missing, log.read())


if __name__ == "__main__":
    if MISSING:
        print(f"SKIPPED: {MISSING}")
        if os.environ.get("OBJMEM_REQUIRE_ROS") == "1":
            print("OBJMEM_REQUIRE_ROS=1: ROS is required here", file=sys.stderr)
            sys.exit(1)
        sys.exit(77)
    unittest.main(verbosity=2)
