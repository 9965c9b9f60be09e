#!/usr/bin/python3
"""objmem_bridge: a ROS 1 node that makes objmem part of a perception
pipeline (Debian's python3-rospy; the objmem Python client).

Subscribes
  objmem/cloud        sensor_msgs/PointCloud2, one segmented object each:
                      recognized, the message forwarded as it is
  objmem/scene        sensor_msgs/PointCloud2, a whole frame (organized or
                      not): its table found and every object on it
                      recognized (RecognizeScene)
  objmem/track        sensor_msgs/PointCloud2, a camera's frames in stamp
                      order: one tracking session for the topic
                      (TrackFrame per frame), the camera's pose from tf
                      when ~fixed_frame is set (else the camera is fixed)
  objmem/label        std_msgs/String JSON: {"recognition_id": ..., "label":
                      ...} corrects that recognition; {"track_id": ...,
                      "label": ..., "views": K} teaches that track of the
                      objmem/track session (up to K views, default the
                      server's); {"label": ...} teaches the last cloud
                      received
Publishes
  objmem/recognition  std_msgs/String JSON: label, known, distance,
                      recognition_id, neighbours, and the input's stamp
                      (secs, nsecs) and frame_id
  objmem/markers      visualization_msgs/MarkerArray: the label as text at
                      the cloud's centroid, for RViz
  objmem/scene_objects  std_msgs/String JSON: the table (coefficients,
                      inlier_count, hull) or the reason there is none, and
                      per object label, known, distance, recognition_id
                      (objmem/label corrects it), point_count, pose
                      (position, orientation x y z w) and box (extents,
                      min, max), with the input's stamp and frame_id
  objmem/scene_markers  visualization_msgs/MarkerArray in the input's
                      frame: a box per object along its oriented box, its
                      label as text above it, the table's hull as a line
                      strip
  objmem/tracks       std_msgs/String JSON per frame of objmem/track: its
                      stamp, frame_id (the fixed frame, else the camera's),
                      session, session_opened, ended (track ids), and per
                      object track_id, track_state, frames_seen,
                      fused_label, confidence, votes, this frame's label,
                      known, distance and recognition_id, centroid, pose
                      and box in frame_id
  objmem/track_markers  visualization_msgs/MarkerArray in that frame: per
                      track a box (CUBE, id = track id) and "#ID LABEL
                      CONFIDENCE" (TEXT) above it; an ended track's deleted
  objmem/errors       std_msgs/String JSON: the gRPC code and message, what
                      was being done, and the input's stamp and frame_id
Parameters
  ~server       objmem-server target (default 127.0.0.1:50051; several
                replicas as ipv4:HOST:PORT,HOST:PORT)
  ~token        bearer token (default $OBJMEM_TOKEN)
  ~tls_ca       PEM CA of the server's certificate (TLS)
  ~robot_id     provenance of what it teaches (default: the node's name)
  ~top_k        neighbours per recognition (default 5)
  ~deadline_ms  per call (default 5000)
  ~queue_size   clouds waiting while the server is busy; the newest win
                (default 2; objmem/scene and objmem/track keep only the
                newest frame)
  ~fixed_frame  the frame objmem/track's camera poses are in (tf's
                fixed_frame -> camera at each frame's stamp); empty: a
                fixed camera (default)
  ~tf_timeout_ms  how long a frame waits for its transform (default 100);
                a frame without one is skipped, reported on objmem/errors
  ~track_session  objmem/track's session name (default: the node's name
                and the topic's, e.g. bridge.objmem.track)

Run: `build/client/ros/objmem-bridge _server:=HOST:PORT` (a launcher that
finds this build's Python client and generated objmem.v1 modules), or
`ROS_PACKAGE_PATH=build/client/ros roslaunch objmem objmem_bridge.launch
server:=HOST:PORT` with every parameter as an argument.
The node never dies on a bad cloud or a lost server: every failure is
published on objmem/errors, and gRPC reconnects by itself.
"""

import json
import math
import re
import threading

import grpc
import rospy
from geometry_msgs.msg import Point
from sensor_msgs import point_cloud2
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import String
from visualization_msgs.msg import Marker, MarkerArray

from objmem import DEFAULT_ADDRESS, MemoryClient


def stamp_of(message):
    stamp = message.header.stamp
    return {"secs": stamp.secs, "nsecs": stamp.nsecs}


def box_marker(header, ns, marker_id, item, rgba):
    """A CUBE along an answer's oriented box (box_center, box_orientation,
    box_extents: a scene object's or a track's)."""
    box = Marker(header=header, ns=ns, id=marker_id, type=Marker.CUBE, action=Marker.ADD)
    box.pose.position.x, box.pose.position.y, box.pose.position.z = (
        item.box_center.x, item.box_center.y, item.box_center.z)
    q = item.box_orientation
    box.pose.orientation.x, box.pose.orientation.y = q.x, q.y
    box.pose.orientation.z, box.pose.orientation.w = q.z, q.w
    box.scale.x, box.scale.y, box.scale.z = (
        max(item.box_extents.x, 1e-3), max(item.box_extents.y, 1e-3),
        max(item.box_extents.z, 1e-3))
    box.color.r, box.color.g, box.color.b, box.color.a = rgba
    return box


def text_marker(header, ns, marker_id, text, x, y, z):
    """White text facing the viewer at (x, y, z)."""
    marker = Marker(header=header, ns=ns, id=marker_id, type=Marker.TEXT_VIEW_FACING,
                    action=Marker.ADD, text=text)
    marker.pose.position.x, marker.pose.position.y, marker.pose.position.z = x, y, z
    marker.pose.orientation.w = 1.0
    marker.scale.z = 0.04
    marker.color.r = marker.color.g = marker.color.b = marker.color.a = 1.0
    return marker


def centroid(cloud):
    """The mean of the cloud's finite points, or None."""
    total = [0.0, 0.0, 0.0]
    count = 0
    for x, y, z in point_cloud2.read_points(cloud, field_names=("x", "y", "z"), skip_nans=True):
        if math.isfinite(x) and math.isfinite(y) and math.isfinite(z):
            total[0] += x
            total[1] += y
            total[2] += z
            count += 1
    return [t / count for t in total] if count else None


class Bridge:
    def __init__(self):
        name = rospy.get_name().strip("/")
        robot = (rospy.get_param("~robot_id", "")
                 or re.sub(r"[^A-Za-z0-9._:-]", ".", name) or "ros")
        self.top_k = int(rospy.get_param("~top_k", 5))
        queue_size = int(rospy.get_param("~queue_size", 2))
        server = rospy.get_param("~server", DEFAULT_ADDRESS)
        self.client = MemoryClient(
            server, robot_id=robot,
            timeout=float(rospy.get_param("~deadline_ms", 5000)) / 1000.0,
            token=rospy.get_param("~token", "") or None,
            tls_ca=rospy.get_param("~tls_ca", "") or None)
        self.last_cloud = None
        self.lock = threading.Lock()
        self.recognitions = rospy.Publisher("objmem/recognition", String, queue_size=10)
        self.markers = rospy.Publisher("objmem/markers", MarkerArray, queue_size=10)
        self.errors = rospy.Publisher("objmem/errors", String, queue_size=10)
        # rospy drops the oldest messages beyond queue_size: the newest win.
        rospy.Subscriber("objmem/cloud", PointCloud2, self.on_cloud, queue_size=queue_size,
                         buff_size=1 << 24)
        rospy.Subscriber("objmem/label", String, self.on_label, queue_size=10)
        self.scene_objects = rospy.Publisher("objmem/scene_objects", String, queue_size=10)
        self.scene_markers = rospy.Publisher("objmem/scene_markers", MarkerArray,
                                             queue_size=10)
        # A frame is several MB: the newest one only.
        rospy.Subscriber("objmem/scene", PointCloud2, self.on_scene, queue_size=1,
                         buff_size=1 << 26)
        self.fixed_frame = rospy.get_param("~fixed_frame", "")
        self.tf_timeout = rospy.Duration(float(rospy.get_param("~tf_timeout_ms", 100)) / 1000.0)
        self.tf = None
        if self.fixed_frame:
            import tf2_ros  # python3-tf2-ros: only a posed camera needs it
            self.tf = tf2_ros.Buffer()
            self.tf_listener = tf2_ros.TransformListener(self.tf)
        topic = rospy.resolve_name("objmem/track")
        self.track_session = (rospy.get_param("~track_session", "") or re.sub(
            r"[^A-Za-z0-9_-]+", ".", "%s/%s" % (name, topic)).strip(".")[-64:].lstrip("."))
        self.tracks = rospy.Publisher("objmem/tracks", String, queue_size=10)
        self.track_markers = rospy.Publisher("objmem/track_markers", MarkerArray,
                                             queue_size=10)
        rospy.Subscriber("objmem/track", PointCloud2, self.on_track, queue_size=1,
                         buff_size=1 << 26)
        rospy.loginfo("objmem_bridge: robot %s, server %s", robot, server)

    def report(self, action, code, message, cloud=None):
        error = {"action": action, "code": code, "message": message}
        if cloud is not None:
            error.update(stamp=stamp_of(cloud), frame_id=cloud.header.frame_id)
        rospy.logwarn("objmem_bridge: %s failed: %s: %s", action, code, message)
        self.errors.publish(String(data=json.dumps(error)))

    def on_cloud(self, cloud):
        with self.lock:
            self.last_cloud = cloud
        try:
            answer = self.client.recognize(cloud, top_k=self.top_k)
        except grpc.RpcError as error:
            self.report("recognize", error.code().name, error.details(), cloud)
            return
        except Exception as error:  # a message the client cannot even send
            self.report("recognize", "INVALID_ARGUMENT", str(error), cloud)
            return
        result = {
            "label": answer.label, "known": answer.known, "distance": answer.distance,
            "recognition_id": answer.recognition_id,
            "neighbours": [{"instance_id": n.instance_id, "label": n.label,
                            "distance": n.distance} for n in answer.neighbours],
            "stamp": stamp_of(cloud), "frame_id": cloud.header.frame_id,
        }
        self.recognitions.publish(String(data=json.dumps(result)))
        self.publish_marker(cloud, answer.label if answer.known else "unknown")

    def on_scene(self, cloud):
        try:
            answer = self.client.recognize_scene(cloud, top_k=self.top_k)
        except grpc.RpcError as error:
            self.report("recognize_scene", error.code().name, error.details(), cloud)
            return
        except Exception as error:  # a message the client cannot even send
            self.report("recognize_scene", "INVALID_ARGUMENT", str(error), cloud)
            return
        vector = lambda v: [v.x, v.y, v.z]
        result = {
            "plane": None, "reason": answer.reason, "objects": [],
            "objects_not_recognized": answer.objects_not_recognized,
            "objects_not_described": answer.objects_not_described,
            "stamp": stamp_of(cloud), "frame_id": cloud.header.frame_id,
        }
        if answer.HasField("plane"):
            result["plane"] = {"coefficients": list(answer.plane.coefficients),
                               "inlier_count": answer.plane.inlier_count,
                               "noise": {
                                   "band": answer.plane.noise.band,
                                   "spread": list(answer.plane.noise.spread)},
                               "hull": [vector(c) for c in answer.plane.hull]}
        for item in answer.objects:
            r = item.recognition
            q = item.box_orientation
            result["objects"].append({
                "label": r.label, "known": r.known, "distance": r.distance,
                "recognition_id": r.recognition_id, "point_count": item.point_count,
                "pose": {"position": vector(item.box_center),
                         "orientation": [q.x, q.y, q.z, q.w]},
                "box": {"extents": vector(item.box_extents), "min": vector(item.min),
                        "max": vector(item.max)},
                "centroid": vector(item.centroid)})
        self.scene_objects.publish(String(data=json.dumps(result)))
        self.scene_objects_markers(cloud, answer)

    def camera_pose(self, cloud):
        """The camera in the fixed frame at the frame's stamp, from tf:
        ((x, y, z), (qx, qy, qz, qw)), None without ~fixed_frame; raises
        LookupError when tf has none within ~tf_timeout_ms."""
        if self.tf is None:
            return None
        try:
            found = self.tf.lookup_transform(self.fixed_frame, cloud.header.frame_id,
                                             cloud.header.stamp, self.tf_timeout)
        except Exception as error:  # tf2's Lookup, Connectivity, Extrapolation
            raise LookupError("no transform %s -> %s at the frame's stamp: %s"
                              % (self.fixed_frame, cloud.header.frame_id, error))
        t, q = found.transform.translation, found.transform.rotation
        return (t.x, t.y, t.z), (q.x, q.y, q.z, q.w)

    def on_track(self, cloud):
        try:
            pose = self.camera_pose(cloud)
        except LookupError as error:
            self.report("track", "UNAVAILABLE", str(error), cloud)
            return
        try:
            answer = self.client.track_frame(
                self.track_session, cloud, stamp=cloud.header.stamp.to_sec(),
                frame_id=cloud.header.frame_id, camera_pose=pose,
                fixed_frame=self.fixed_frame if pose else "", top_k=self.top_k)
        except grpc.RpcError as error:
            self.report("track", error.code().name, error.details(), cloud)
            return
        except Exception as error:  # a message the client cannot even send
            self.report("track", "INVALID_ARGUMENT", str(error), cloud)
            return
        vector = lambda v: [v.x, v.y, v.z]
        states = {1: "tentative", 2: "confirmed", 3: "lost"}
        result = {"stamp": stamp_of(cloud), "frame_id": answer.frame_id,
                  "session": answer.session, "session_opened": answer.session_opened,
                  "ended": list(answer.ended), "objects": []}
        for track in answer.objects:
            r, q = track.object.recognition, track.box_orientation
            result["objects"].append({
                "track_id": track.track_id, "track_state": states.get(track.state, "?"),
                "frames_seen": track.frames_seen, "fused_label": track.fused_label,
                "confidence": track.confidence,
                "votes": [{"label": v.label, "evidence": v.evidence} for v in track.votes],
                "label": r.label, "known": r.known, "distance": r.distance,
                "recognition_id": r.recognition_id, "centroid": vector(track.centroid),
                "pose": {"position": vector(track.box_center),
                         "orientation": [q.x, q.y, q.z, q.w]},
                "box": {"extents": vector(track.box_extents), "min": vector(track.min),
                        "max": vector(track.max)}})
        self.tracks.publish(String(data=json.dumps(result)))
        self.publish_track_markers(cloud, answer)

    def publish_track_markers(self, cloud, answer):
        """Each track's box and "#ID LABEL CONFIDENCE" for RViz, in the
        answer's frame; the ended tracks' deleted."""
        header = type(cloud.header)(stamp=cloud.header.stamp, frame_id=answer.frame_id)
        markers = []
        for ended in answer.ended:
            for ns in ("objmem_tracks", "objmem_track_labels"):
                markers.append(Marker(header=header, ns=ns, id=ended, action=Marker.DELETE))
        for track in answer.objects:
            confirmed = track.state == 2
            rgba = (0.1, 0.8, 0.3, 0.4) if confirmed else (0.6, 0.6, 0.6, 0.4)
            markers.append(box_marker(header, "objmem_tracks", track.track_id, track, rgba))
            markers.append(text_marker(
                header, "objmem_track_labels", track.track_id,
                "#%d %s %.2f" % (track.track_id, track.fused_label or "?", track.confidence),
                track.centroid.x, track.centroid.y, track.centroid.z))
        if markers:
            self.track_markers.publish(MarkerArray(markers=markers))

    def scene_objects_markers(self, cloud, answer):
        """The scene's boxes, labels and table hull for RViz."""
        markers = [Marker(header=cloud.header, ns="objmem_scene", action=Marker.DELETEALL)]
        for index, item in enumerate(answer.objects):
            label = item.recognition.label if item.recognition.known else "unknown"
            # The label above the box: its highest point along the sensor's
            # -y (up in a camera's optical frame) is close enough.
            markers.append(box_marker(cloud.header, "objmem_scene_boxes", index, item,
                                      (1.0, 0.85, 0.1, 0.4)))
            markers.append(text_marker(cloud.header, "objmem_scene_labels", index, label,
                                       item.centroid.x, item.min.y - 0.03, item.centroid.z))
        if answer.HasField("plane") and answer.plane.hull:
            hull = Marker(header=cloud.header, ns="objmem_scene_table", id=0,
                          type=Marker.LINE_STRIP, action=Marker.ADD)
            corners = list(answer.plane.hull) + [answer.plane.hull[0]]
            for corner in corners:
                point = Point()
                point.x, point.y, point.z = corner.x, corner.y, corner.z
                hull.points.append(point)
            hull.pose.orientation.w = 1.0
            hull.scale.x = 0.005
            hull.color.g = hull.color.a = 1.0
            markers.append(hull)
        self.scene_markers.publish(MarkerArray(markers=markers))

    def publish_marker(self, cloud, text):
        try:
            where = centroid(cloud)
        except Exception:  # a layout the server accepted but read_points does not
            where = None
        if where is None:
            return
        marker = text_marker(cloud.header, "objmem", 0, text, *where)
        marker.scale.z = 0.05
        marker.lifetime = rospy.Duration(2.0)
        self.markers.publish(MarkerArray(markers=[marker]))

    def on_label(self, message):
        try:
            request = json.loads(message.data)
            if not isinstance(request, dict) or not isinstance(request.get("label"), str):
                raise ValueError("a JSON object with a string label is needed")
            label = request["label"]
            track_id = request.get("track_id")
            views = request.get("views")
            if track_id is not None:
                track_id = int(track_id)
                views = int(views) if views is not None else None
        except (TypeError, ValueError) as error:
            self.report("label", "INVALID_ARGUMENT",
                        'objmem/label takes {"label": ...}, {"recognition_id": ..., '
                        '"label": ...} or {"track_id": ..., "label": ..., "views": K}: %s'
                        % error)
            return
        action = "teach"
        try:
            if track_id is not None:
                action = "correct_track"
                ids = self.client.correct_track(label, self.track_session, track_id, views)
                rospy.loginfo("objmem_bridge: taught track %d as %s (instances %s)",
                              track_id, label, ids)
                return
            if request.get("recognition_id"):
                action = "correct"
                instance = self.client.correct(label, request["recognition_id"])
                rospy.loginfo("objmem_bridge: corrected to %s (instance %d)", label, instance)
                return
            with self.lock:
                cloud = self.last_cloud
            if cloud is None:
                self.report("teach", "FAILED_PRECONDITION", "no cloud received yet to teach")
                return
            instance = self.client.teach(label, cloud)
            rospy.loginfo("objmem_bridge: taught %s (instance %d)", label, instance)
        except grpc.RpcError as error:
            self.report(action, error.code().name, error.details())


def main():
    rospy.init_node("objmem_bridge")
    Bridge()
    rospy.spin()


if __name__ == "__main__":
    main()
