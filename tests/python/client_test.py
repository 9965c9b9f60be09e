"""Runs the Python client against a live objmem-server (started here on an
OS-chosen port with a temporary data directory)."""

import collections
import os
import random
import struct
import subprocess
import sys
import tempfile
import time
import types
import unittest

import grpc

from objmem import MemoryClient

SERVER = os.environ["OBJMEM_SERVER_BINARY"]


def synthetic_view(seed, n=400):
    """A box-shaped view with its own size and a colour."""
    rng = random.Random(seed)
    sx, sy, sz = 0.05 + 0.02 * seed, 0.03 + 0.01 * seed, 0.02
    xyz = []
    for _ in range(n):
        xyz += [rng.uniform(-sx, sx), rng.uniform(-sy, sy), rng.uniform(-sz, sz)]
    rgb = bytes([(40 * seed) % 256, 80, 200] * n)
    return xyz, rgb


class PythonClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.TemporaryDirectory()
        port_file = os.path.join(cls.dir.name, "port")
        cls.server = subprocess.Popen(
            [SERVER, "--listen", "127.0.0.1:0", "--data-dir",
             os.path.join(cls.dir.name, "data"), "--port-file", port_file,
             "--color-space", "hsv", "--color-weight", "0.5"],
            stderr=subprocess.DEVNULL)
        for _ in range(500):
            if os.path.exists(port_file) and open(port_file).read().strip():
                break
            time.sleep(0.01)
        address = "127.0.0.1:" + open(port_file).read().strip()
        cls.address = address
        cls.client = MemoryClient(address, robot_id="python-test")
        for _ in range(500):
            try:
                cls.client.info()
                break
            except grpc.RpcError:
                time.sleep(0.01)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        cls.server.terminate()
        cls.server.wait(timeout=20)
        cls.dir.cleanup()

    def test_teach_recognize_correct(self):
        ids = [self.client.teach("box%d" % s, *synthetic_view(s)) for s in range(3)]
        self.assertEqual(len(set(ids)), 3)
        answer = self.client.recognize(*synthetic_view(1), top_k=2)
        self.assertTrue(answer.known)
        self.assertEqual(answer.label, "box1")
        self.assertEqual(answer.distance, 0.0)
        self.assertEqual(len(answer.neighbours), 2)
        corrected = self.client.correct("crate", answer.recognition_id)
        self.assertGreater(corrected, max(ids))
        categories = self.client.categories()
        self.assertEqual(categories["crate"], 1)
        self.assertEqual(self.client.info().config.color_space, "hsv")

    def test_numpy_arrays_and_point_cloud2_messages(self):
        import numpy
        xyz, rgb = synthetic_view(11)
        points = numpy.array(xyz, dtype=numpy.float64).reshape(-1, 3)
        colors = numpy.frombuffer(rgb, dtype=numpy.uint8).reshape(-1, 3)
        self.client.teach("numpy-box", points, colors)
        # The same view as a big-endian PointCloud2 with an extra field: any
        # object with the message's attributes, and a real sensor_msgs
        # message (python3-sensor-msgs, ROS's: required where
        # OBJMEM_REQUIRE_ROS=1, as in CI).
        data = b"".join(struct.pack(">fffIf", *p, (int(c[0]) << 16) | (int(c[1]) << 8) | int(c[2]),
                                    0.5)
                        for p, c in zip(points.tolist(), colors))
        fields = [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("rgb", 12, 6), ("intensity", 16, 7)]
        field = collections.namedtuple("PointField", "name offset datatype count")
        lookalike = types.SimpleNamespace(
            height=1, width=len(points), is_bigendian=True, point_step=20,
            row_step=20 * len(points), data=data, is_dense=True,
            fields=[field(n, o, d, 1) for n, o, d in fields],
            header=types.SimpleNamespace(frame_id="camera"))
        answer = self.client.recognize(lookalike)
        self.assertEqual(answer.label, "numpy-box")
        self.assertAlmostEqual(answer.distance, 0.0, places=5)
        try:
            from sensor_msgs.msg import PointCloud2, PointField
        except ImportError:
            if os.environ.get("OBJMEM_REQUIRE_ROS") == "1":
                raise
            self.skipTest("sensor_msgs is not installed (python3-sensor-msgs)")
        message = PointCloud2(
            height=1, width=len(points), is_bigendian=True, point_step=20,
            row_step=20 * len(points), data=data, is_dense=True,
            fields=[PointField(name=n, offset=o, datatype=d, count=1) for n, o, d in fields])
        message.header.frame_id = "camera"
        answer = self.client.recognize(message)
        self.assertEqual(answer.label, "numpy-box")
        self.assertAlmostEqual(answer.distance, 0.0, places=5)
        # A bad layout is the server's INVALID_ARGUMENT naming the field.
        message.fields = message.fields[1:]
        with self.assertRaises(grpc.RpcError) as raised:
            self.client.recognize(message)
        self.assertEqual(raised.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("no field 'x'", raised.exception.details())
        with self.assertRaises(ValueError):
            MemoryClient.cloud(message, rgb=b"\x01\x02\x03")

    def test_a_tls_ca_that_cannot_be_read_is_refused(self):
        # Never a plaintext channel in its place.
        with tempfile.TemporaryDirectory() as folder:
            empty = os.path.join(folder, "empty.pem")
            open(empty, "wb").close()
            with self.assertRaises(ValueError) as raised:
                MemoryClient(self.address, tls_ca=empty)
            self.assertIn(empty + " cannot be read, or is empty", str(raised.exception))
            with self.assertRaises(IsADirectoryError):
                MemoryClient(self.address, tls_ca=folder)
            with self.assertRaises(FileNotFoundError):
                MemoryClient(self.address, tls_ca=os.path.join(folder, "missing.pem"))

    def test_the_robot_id_defaults_to_the_host_name(self):
        from objmem import default_robot_id
        client = MemoryClient(self.address)
        try:
            client.teach("hostbox", *synthetic_view(21))
            response = client.list_categories()
            robots = {c.name: list(c.robot_ids) for c in response.categories}
            self.assertEqual(robots["hostbox"], [default_robot_id()])
            self.assertRegex(default_robot_id(), r"^[A-Za-z0-9._:-]+$")
        finally:
            client.close()

    def test_reads_name_the_version_of_the_clients_writes(self):
        # A target naming several servers (here one, twice), round robin.
        client = MemoryClient("ipv4:%s,%s" % (self.address, self.address), robot_id="python-rr")
        try:
            self.assertEqual(client.memory_version, 0)
            client.teach("ball", *synthetic_view(7))
            written = client.memory_version
            self.assertGreater(written, 0)
            self.assertEqual(client.categories()["ball"], 1)
            self.assertGreaterEqual(client.info().memory_version, written)
            # A version this server has not reached: refused after the wait.
            client.memory_version = written + 1000
            with self.assertRaises(grpc.RpcError) as raised:
                client.categories()
            self.assertEqual(raised.exception.code(), grpc.StatusCode.UNAVAILABLE)
            self.assertIn("replica behind", raised.exception.details())
        finally:
            client.close()

    def test_server_reflection_lists_the_service(self):
        # ServerReflectionRequest{list_services: "*"} (field 7), sent raw:
        # standard tools (grpcurl, grpc_cli) discover the API this way.
        call = self.client._channel.stream_stream(
            "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo")
        responses = list(call(iter([b"\x3a\x01*"]), timeout=10))
        self.assertEqual(len(responses), 1)
        self.assertIn(b"objmem.v1.PerceptualMemory", responses[0])
        self.assertIn(b"grpc.health.v1.Health", responses[0])

    def test_errors_carry_status_and_message(self):
        with self.assertRaises(grpc.RpcError) as raised:
            self.client.teach("", *synthetic_view(4))
        self.assertEqual(raised.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("label is empty", raised.exception.details())
        with self.assertRaises(grpc.RpcError) as raised:
            self.client.correct("x", "no-such-id")
        self.assertEqual(raised.exception.code(), grpc.StatusCode.NOT_FOUND)


    def test_every_call_of_the_api(self):
        from objmem import ObjmemError
        client = MemoryClient(self.address, robot_id="python-all")
        try:
            client.wait_until_serving(timeout=10)
            # Teach, correct with a view given again, and by recognition id.
            taught = [client.teach("crate", *synthetic_view(31)) for _ in range(3)]
            fixed = client.correct("tray", points=synthetic_view(32)[0],
                                   rgb=synthetic_view(32)[1])
            answer = client.recognize(*synthetic_view(32))
            self.assertEqual(answer.label, "tray")
            with self.assertRaises(ValueError):
                client.correct("tray")
            # Listing, page by page, and one instance with its view.
            page = client.list_instances("crate", page_size=2)
            self.assertEqual(len(page.instances), 2)
            self.assertTrue(page.next_page_token)
            self.assertEqual([i.instance_id for i in client.instances("crate")], taught)
            self.assertEqual([i.instance_id for i in client.instances(robot_id="python-all")],
                             taught + [fixed])
            got = client.get_instance(fixed, include_cloud=True)
            self.assertEqual(got.label, "tray")
            self.assertEqual(got.event, 2)  # LEARNING_EVENT_CORRECT
            self.assertEqual(len(got.cloud.xyz), len(synthetic_view(32)[0]))
            # The stream: one answer per view, an error for one view alone.
            answers = list(client.recognize_stream(
                [synthetic_view(31), ([], b""), synthetic_view(32)], top_k=2))
            self.assertEqual([a.sequence for a in answers], [0, 1, 2])
            self.assertEqual(answers[0].result.label, "crate")
            self.assertEqual(answers[1].code, 3)  # INVALID_ARGUMENT
            self.assertEqual(len(answers[2].result.neighbours), 2)
            # The review queue: a view nobody taught, answered between
            # crate and tray, waits for review (offered within a second).
            client.recognize(*synthetic_view(40))
            deadline = time.time() + 10
            while not client.review() and time.time() < deadline:
                time.sleep(0.05)
            entry = client.review()[0]
            self.assertEqual(entry.robot_id, "python-all")
            self.assertEqual(entry.reason, "small-margin")
            self.assertEqual(len(client.review_entry(entry.entry_id).cloud.xyz),
                             3 * entry.point_count)
            stored = client.answer_review(entry.entry_id, "correct", "basket")
            self.assertGreater(stored, 0)
            self.assertEqual(client.get_instance(stored).label, "basket")
            with self.assertRaises(ObjmemError) as raised:
                client.answer_review(entry.entry_id, "confirm")
            self.assertEqual(raised.exception.code(), grpc.StatusCode.FAILED_PRECONDITION)
            self.assertIn("python-all", raised.exception.details())
            self.assertEqual(client.review(answered=True)[0].action, "correct")
            with self.assertRaises(ValueError):
                client.answer_review(entry.entry_id, "maybe")
            # Delete, forget, and the errors they raise after.
            client.delete_instance(taught[0])
            with self.assertRaises(ObjmemError) as raised:
                client.get_instance(taught[0])
            self.assertEqual(raised.exception.code(), grpc.StatusCode.NOT_FOUND)
            self.assertIn(str(taught[0]), raised.exception.details())
            self.assertEqual(client.forget_category("crate"), 2)
            with self.assertRaises(ObjmemError) as raised:
                client.forget_category("crate")
            self.assertEqual(raised.exception.code(), grpc.StatusCode.NOT_FOUND)
            self.assertNotIn("crate", client.categories())
            # A backup of the server's database.
            destination = os.path.join(self.dir.name, "copy.db")
            backup = client.backup(destination)
            self.assertGreater(backup.bytes, 0)
            self.assertTrue(os.path.exists(destination))
        finally:
            client.close()

    def test_tracking_over_frames_and_the_stream(self):
        from objmem import ObjmemError

        def frame(shift=0.0):
            """A 100 x 100 organized frame: a table with a box on it."""
            xyz, rgb = [], bytearray()
            for v in range(100):
                for u in range(100):
                    box = 40 <= u - int(shift) < 60 and 40 <= v < 60
                    xyz += [-0.3 + 0.006 * u, 0.33 if box else 0.4, 0.7 + 0.006 * v]
                    rgb += bytes([200, 60, 40] if box else [120, 120, 120])
            return dict(points=xyz, rgb=bytes(rgb), width=100, height=100,
                        min_plane_points=1000)

        client = MemoryClient(self.address, robot_id="python-track")
        try:
            ids = []
            for i in range(3):
                answer = client.track_frame("desk", stamp=float(i), **frame())
                self.assertEqual(answer.session, "desk")
                self.assertEqual(answer.session_opened, i == 0)
                self.assertEqual(len(answer.objects), 1, answer.scene.reason)
                ids.append(answer.objects[0].track_id)
            self.assertEqual(len(set(ids)), 1)
            self.assertEqual(answer.objects[0].state, 2)  # TRACK_STATE_CONFIRMED
            # Another robot watches the session: listed, its latest frame,
            # the next frame's points once watched.
            watcher = MemoryClient(self.address, robot_id="python-watch")
            try:
                listed = watcher.list_sessions("python-track")
                self.assertEqual([(s.session, s.frames) for s in listed], [("desk", 3)])
                latest = watcher.get_session("desk", robot_id="python-track",
                                             include_cloud=True)
                self.assertEqual(latest.latest.frame, 2)
                self.assertEqual(latest.latest.objects[0].track_id, ids[0])
                self.assertEqual(len(latest.cloud.xyz), 0)  # before the watch
                client.track_frame("desk", stamp=2.5, **frame())
                watched = watcher.get_session("desk", robot_id="python-track",
                                              include_cloud=True, after_frame=2)
                self.assertEqual(watched.latest.frame, 3)
                self.assertEqual(len(watched.cloud.xyz), 3 * 100 * 100)
                self.assertFalse(watcher.get_session("desk", robot_id="python-track",
                                                     after_frame=3).HasField("latest"))
                with self.assertRaises(ObjmemError) as raised:
                    watcher.get_session("desk")  # its own: none
                self.assertEqual(raised.exception.code(), grpc.StatusCode.NOT_FOUND)
            finally:
                watcher.close()
            # Teach the track; the next frame says it.
            taught = client.correct_track("box", "desk", ids[0], views=2)
            self.assertTrue(1 <= len(taught) <= 2)
            again = client.track_frame("desk", stamp=3.0, **frame())
            self.assertEqual(again.objects[0].fused_label, "box")
            # Where the box was last seen.
            seen = client.find_objects("box", robot_id="python-track")
            self.assertEqual(len(seen), 1)
            self.assertEqual(seen[0].track_id, ids[0])
            self.assertEqual(seen[0].session, "desk")
            self.assertAlmostEqual(seen[0].position.y, again.objects[0].centroid.y, places=5)
            self.assertEqual(client.find_objects("crate"), [])
            with self.assertRaises(ObjmemError) as raised:
                client.find_objects(limit=1001)
            self.assertEqual(raised.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
            self.assertIn("limit is 1001", raised.exception.details())
            # Refusals raise with the field named.
            with self.assertRaises(ObjmemError) as raised:
                client.track_frame("desk", stamp=1.0, **frame())
            self.assertEqual(raised.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
            self.assertIn("must not go back", raised.exception.details())
            with self.assertRaises(ObjmemError) as raised:
                client.correct_track("box", "nowhere", 1)
            self.assertEqual(raised.exception.code(), grpc.StatusCode.NOT_FOUND)
            # The stream: one session, one answer per frame, a bad frame's
            # error in its answer.
            answers = list(client.track_scenes(
                "stream", [dict(frame(), stamp=0.0), dict(frame(), stamp=-1.0),
                           dict(frame(), stamp=1.0)],
                tracking={"confirm_frames": 2}))
            self.assertEqual(len(answers), 3)
            self.assertEqual(answers[0].code, 0)
            self.assertEqual(answers[1].code, 3)  # INVALID_ARGUMENT
            self.assertEqual(answers[2].objects[0].track_id, answers[0].objects[0].track_id)
            self.assertEqual(answers[2].objects[0].state, 2)  # confirmed at 2
        finally:
            client.close()

    def test_help_reads_as_a_manual(self):
        import inspect
        for name, method in inspect.getmembers(MemoryClient, inspect.isfunction):
            if name.startswith("_"):
                continue
            self.assertTrue(inspect.getdoc(method), f"{name} has no docstring")
        self.assertIn("recognition_id", inspect.getdoc(MemoryClient.correct))


class PythonTokensTest(unittest.TestCase):
    """The token calls, on a server of their own: its first admin token
    from --admin-token-file, the door closed to calls without one."""

    def test_an_admin_adds_lists_and_revokes(self):
        from objmem import ObjmemError
        with tempfile.TemporaryDirectory() as folder:
            port_file = os.path.join(folder, "port")
            token_file = os.path.join(folder, "admin-token")
            server = subprocess.Popen(
                [SERVER, "--listen", "127.0.0.1:0", "--data-dir",
                 os.path.join(folder, "data"), "--port-file", port_file,
                 "--admin-token-file", token_file], stderr=subprocess.DEVNULL)
            try:
                for _ in range(500):
                    if os.path.exists(port_file) and open(port_file).read().strip():
                        break
                    time.sleep(0.01)
                address = "127.0.0.1:" + open(port_file).read().strip()
                admin = MemoryClient(address, token=open(token_file).read().strip())
                admin.wait_until_serving(timeout=10)
                self.assertEqual(admin.info().auth, "on")
                added = admin.add_token("arm-5", "teacher")
                self.assertTrue(added.token.startswith("objmem_"))
                self.assertEqual(added.info.robot_id, "arm-5")
                teacher = MemoryClient(address, token=added.token)
                teacher.teach("crate", *synthetic_view(41))
                self.assertEqual([(t.robot_id, t.role) for t in admin.list_tokens()],
                                 [("admin", "admin"), ("arm-5", "teacher")])
                with self.assertRaises(ObjmemError) as raised:
                    teacher.list_tokens()
                self.assertEqual(raised.exception.code(), grpc.StatusCode.PERMISSION_DENIED)
                self.assertIn("needs admin", raised.exception.details())
                self.assertEqual(admin.revoke_token("arm-5"), 1)
                audit = admin.audit()
                self.assertEqual([e.action for e in audit],
                                 ["revoke-token", "teach", "add-token", "add-token"])
                self.assertEqual((audit[1].robot_id, audit[1].target, audit[1].token_id),
                                 ("arm-5", "crate", added.info.sha256_prefix))
                self.assertEqual([e.action for e in admin.audit(robot_id="arm-5")],
                                 ["teach"])
                self.assertEqual(len(admin.audit(limit=1)), 1)
                # A token's own limits: listed, and binding its robot alone.
                slow = admin.add_token("arm-6", "reader", max_calls_per_second=0.5)
                self.assertTrue(slow.info.HasField("max_calls_per_second"))
                self.assertFalse(slow.info.HasField("max_calls_in_flight"))
                self.assertEqual(slow.info.max_calls_per_second, 0.5)
                limited = MemoryClient(address, token=slow.token)
                limited.categories()
                with self.assertRaises(ObjmemError) as raised:
                    limited.categories()
                self.assertEqual(raised.exception.code(),
                                 grpc.StatusCode.RESOURCE_EXHAUSTED)
                self.assertIn("its token's max_calls_per_second",
                              raised.exception.details())
                limited.close()
                self.assertEqual(admin.revoke_token("arm-6"), 1)
                with self.assertRaises(ObjmemError) as raised:
                    admin.add_token("arm-7", "reader", max_calls_in_flight=-1)
                self.assertEqual(raised.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
                self.assertIn("max_calls_in_flight must be 0 (no limit)",
                              raised.exception.details())
                with self.assertRaises(ObjmemError) as raised:
                    admin.audit(limit=5000)
                self.assertEqual(raised.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
                self.assertIn("limit is 5000", raised.exception.details())
                with self.assertRaises(ObjmemError) as raised:
                    teacher.teach("crate", *synthetic_view(41))
                self.assertEqual(raised.exception.code(), grpc.StatusCode.UNAUTHENTICATED)
                anonymous = MemoryClient(address, robot_id="nobody")
                with self.assertRaises(ObjmemError) as raised:
                    anonymous.categories()
                self.assertEqual(raised.exception.code(), grpc.StatusCode.UNAUTHENTICATED)
                for client in (admin, teacher, anonymous):
                    client.close()
            finally:
                server.terminate()
                server.wait(timeout=20)


if __name__ == "__main__":
    unittest.main(verbosity=2)
