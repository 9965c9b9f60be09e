#!/usr/bin/python3
"""Issue 43 §7: the ROS bridge on a real VGA frame published at 30 Hz, as a
new user would run it: rosmaster, objmem-server and objmem-bridge on
loopback, this script publishing the real stereo frame of
shared/datasets/scenes (640 x 480, x y z rgb) on objmem/scene or objmem/track
with each message stamped as it is sent, and counting the answers: answers
per second, and from the frame's stamp to its answer's arrival, p50 and p90.
Then the parts around the bridge (a roscpp node), each alone in this
process: rospy's serialization of the message (the publisher's), the gRPC
call itself (from the Python client, which sends the same request), and
rospy's transport of the frame to a subscriber.

  tests/benchmarks/ros_bridge_latency.py BUILD_DIR SCENE.pcd [SECONDS]

(OBJMEM_TRACK_FIRST=1 measures objmem/track before objmem/scene.)

Debian's python3 (rospy); nothing leaves 127.0.0.1.
"""

import io
import json
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request

import numpy
import rospy
from sensor_msgs.msg import PointCloud2, PointField
from std_msgs.msg import String


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_file(path, process, what):
    deadline = time.monotonic() + 60
    while not (os.path.exists(path) and open(path).read().strip()):
        if process.poll() is not None or time.monotonic() > deadline:
            raise SystemExit(f"{what} did not start")
        time.sleep(0.05)
    return int(open(path).read().strip())


def frame_message(decoded, width, height):
    """The decoded frame as a PointCloud2: x y z FLOAT32, rgb UINT32."""
    xyz = numpy.array([numpy.nan if v is None else v for v in decoded["xyz"]],
                      dtype=numpy.float32).reshape(-1, 3)
    rgb = numpy.array(decoded["rgb"], dtype=numpy.uint32).reshape(-1, 3)
    packed = (rgb[:, 0] << 16) | (rgb[:, 1] << 8) | rgb[:, 2]
    points = numpy.zeros(len(xyz), dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"),
                                          ("rgb", "<u4")])
    points["x"], points["y"], points["z"], points["rgb"] = xyz[:, 0], xyz[:, 1], xyz[:, 2], packed
    message = PointCloud2()
    message.header.frame_id = "head_camera"
    message.height, message.width = height, width
    message.fields = [PointField(name=n, offset=o, datatype=d, count=1)
                      for n, o, d in (("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("rgb", 12, 6))]
    message.is_bigendian = False
    message.point_step = 16
    message.row_step = 16 * width
    message.data = points.tobytes()
    message.is_dense = False
    return message


def percentile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(q * (len(values) - 1)))] if values else float("nan")


def main():
    build, scene = sys.argv[1], sys.argv[2]
    seconds = float(sys.argv[3]) if len(sys.argv) > 3 else 20.0
    sys.path.insert(0, os.path.join(build, "python"))
    from objmem import MemoryClient

    folder = tempfile.mkdtemp(prefix="objmem-ros-latency-")
    logs = []

    def spawn(command, name, environment):
        log = open(os.path.join(folder, name + ".log"), "w")
        logs.append(log)
        return subprocess.Popen(command, env=environment, stdout=log, stderr=log)

    environment = dict(os.environ, ROS_HOSTNAME="127.0.0.1", ROS_HOME=folder,
                       ROS_LOG_DIR=os.path.join(folder, "log"))
    environment["ROS_MASTER_URI"] = f"http://127.0.0.1:{free_port()}"
    os.environ.update(environment)
    port_file, http_file = os.path.join(folder, "port"), os.path.join(folder, "http")
    server = spawn([os.path.join(build, "server/objmem-server"), "--listen", "127.0.0.1:0",
                    "--port-file", port_file, "--http-listen", "127.0.0.1:0",
                    "--http-port-file", http_file, "--data-dir",
                    os.path.join(folder, "data")], "server", environment)
    port = wait_for_file(port_file, server, "objmem-server")
    http = wait_for_file(http_file, server, "objmem-server's HTTP")
    master = spawn(["/usr/bin/rosmaster", "--core", "-p",
                    environment["ROS_MASTER_URI"].rsplit(":", 1)[1]], "master", environment)
    processes = [server, master]
    try:
        client = MemoryClient(f"127.0.0.1:{port}", robot_id="latency")
        for _ in range(300):
            try:
                client.info()
                break
            except Exception:
                time.sleep(0.1)
        data = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data")
        for category in ("cup", "plate", "pepsi"):
            for view in (0, 1):
                with open(os.path.join(data, category, f"{category}_{view}.pcd"), "rb") as f:
                    request = urllib.request.Request(
                        f"http://127.0.0.1:{http}/v1/teach?label={category}", data=f.read(),
                        headers={"Content-Type": "application/octet-stream",
                                 "X-Objmem-Client": "console"})
                    urllib.request.urlopen(request).read()
        with open(scene, "rb") as f:
            request = urllib.request.Request(
                f"http://127.0.0.1:{http}/v1/decode", data=f.read(),
                headers={"Content-Type": "application/octet-stream",
                         "X-Objmem-Client": "console"})
            decoded = json.loads(urllib.request.urlopen(request).read())
        message = frame_message(decoded, 640, 480)
        bridge = spawn([os.path.join(build, "client/ros/objmem-bridge"), "__name:=bridge",
                        f"_server:=127.0.0.1:{port}", "_top_k:=1"], "bridge", environment)
        processes.insert(0, bridge)
        rospy.init_node("latency", anonymous=True, disable_signals=True)

        # Where the time goes, each part alone (30 rounds, medians).
        def timed(work, rounds=30):
            times = []
            for _ in range(rounds):
                start = time.perf_counter()
                work()
                times.append(1000 * (time.perf_counter() - start))
            return statistics.median(times)

        parts = {
            "rospy serialize (publisher)": timed(lambda: message.serialize(io.BytesIO())),
        }
        # The two calls taken in turn, so that both see the same machine.
        scene_times, track_times = [], []
        for round in range(30):
            start = time.perf_counter()
            client.recognize_scene(message, top_k=1)
            scene_times.append(1000 * (time.perf_counter() - start))
            start = time.perf_counter()
            client.track_frame("latency-alone", message, stamp=round, top_k=1)
            track_times.append(1000 * (time.perf_counter() - start))
        parts["RecognizeScene from Python"] = statistics.median(scene_times)
        parts["TrackFrame from Python"] = statistics.median(track_times)

        # rospy's transport of the frame alone: published here at 30 Hz to
        # a subscriber of this process (its own thread), stamp to callback.
        probe = []
        probe_subscriber = rospy.Subscriber(
            "objmem_probe", PointCloud2,
            lambda m: probe.append(1000 * (rospy.Time.now() - m.header.stamp).to_sec()),
            queue_size=1, buff_size=1 << 26)
        probe_publisher = rospy.Publisher("objmem_probe", PointCloud2, queue_size=1)
        while probe_publisher.get_num_connections() == 0:
            time.sleep(0.1)
        rate = rospy.Rate(30)
        for _ in range(150):
            message.header.stamp = rospy.Time.now()
            probe_publisher.publish(message)
            rate.sleep()
        time.sleep(0.5)
        probe_subscriber.unregister()
        probe_publisher.unregister()
        parts["rospy transport, stamp to callback (p50)"] = percentile(probe, 0.5)
        parts["rospy transport, frames delivered of 150"] = len(probe)

        results = {"parts_ms": parts, "topics": {}}
        topics = [("objmem/scene", "objmem/scene_objects"), ("objmem/track", "objmem/tracks")]
        if os.environ.get("OBJMEM_TRACK_FIRST") == "1":
            topics.reverse()
        for topic, answers_topic in topics:
            arrivals = []
            lock = threading.Lock()

            def receive(answer):
                now = rospy.Time.now().to_sec()
                body = json.loads(answer.data)
                sent = body["stamp"]["secs"] + body["stamp"]["nsecs"] * 1e-9
                with lock:
                    arrivals.append(now - sent)
            subscriber = rospy.Subscriber(answers_topic, String, receive, queue_size=100)
            publisher = rospy.Publisher(topic, PointCloud2, queue_size=1)
            deadline = time.monotonic() + 60
            while publisher.get_num_connections() == 0 or subscriber.get_num_connections() == 0:
                if time.monotonic() > deadline:
                    raise SystemExit("the bridge never connected")
                time.sleep(0.1)
            time.sleep(1)
            rate = rospy.Rate(30)
            published = 0
            start = time.monotonic()
            while time.monotonic() - start < seconds:
                message.header.stamp = rospy.Time.now()
                publisher.publish(message)
                published += 1
                rate.sleep()
            time.sleep(1)  # the last answers
            subscriber.unregister()
            publisher.unregister()
            with lock:
                latencies = [1000 * a for a in arrivals]
            results["topics"][topic] = {
                "published_per_s": published / seconds,
                "answers_per_s": len(latencies) / seconds,
                "p50_ms": percentile(latencies, 0.5),
                "p90_ms": percentile(latencies, 0.9),
            }
        print(json.dumps(results, indent=1))
    finally:
        for process in processes:
            process.terminate()
        for process in processes:
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()
        for log in logs:
            log.close()


if __name__ == "__main__":
    main()
