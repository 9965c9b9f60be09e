"""The Python client of objmem-server, over the stubs generated from
proto/objmem/v1/perceptual_memory.proto into objmem.v1 (grpcio, protobuf).

    from objmem import MemoryClient
    client = MemoryClient("127.0.0.1:50051", robot_id="arm-1")
    client.teach("cup", xyz, rgb)        # xyz: flat list of floats, rgb: bytes
    answer = client.recognize(xyz, rgb, top_k=3)
    client.teach("cup", points, colors)  # NumPy: N×3 float, N×3 uint8
    answer = client.recognize(msg)       # a sensor_msgs/PointCloud2 (rospy, rclpy)

A PointCloud2 message travels as it is (field for field; the server decodes
it), with its header's frame_id; any object with the message's attributes
will do (height, width, fields, is_bigendian, point_step, row_step, data,
is_dense).

Several replicas of one memory: the address may name them all,
"ipv4:127.0.0.1:50051,127.0.0.1:50052", or be a DNS name with several
addresses; calls are spread by gRPC's round_robin policy. The client
remembers the highest memory_version its writes were answered with and sends
it as min_memory_version with its reads, so it reads its own writes whichever
replica answers.

Every RPC of objmem.v1.PerceptualMemory has its method here. A failed call
raises ObjmemError, a grpc.RpcError that carries the server's status code
(code()) and message (details()), as the C++ client's absl::Status does.
"""

from __future__ import annotations

import os
import re
import socket
import time
from typing import Iterable, Iterator, List, Optional

import grpc

from objmem.v1 import perceptual_memory_pb2 as pb
from objmem.v1 import perceptual_memory_pb2_grpc as pb_grpc

# Where objmem-server listens unless told (its --listen default).
DEFAULT_ADDRESS = "127.0.0.1:50051"


def default_robot_id() -> str:
    """This machine's host name as a robot id (x-robot-id's characters:
    letters, digits and . _ : -), or "python" when it has none."""
    return re.sub(r"[^A-Za-z0-9._:-]", ".", socket.gethostname()) or "python"


class ObjmemError(grpc.RpcError):
    """A call the server refused or could not answer: code() is its
    grpc.StatusCode, details() its message (which names the field and the
    limit for bad input)."""

    def __init__(self, code: grpc.StatusCode, message: str):
        super().__init__(f"{code.name}: {message}")
        self._code = code
        self._message = message

    def code(self) -> grpc.StatusCode:
        return self._code

    def details(self) -> str:
        return self._message


# Every unary RPC, and how the client treats it: a read names the memory
# version of this client's writes (min_memory_version: it reads its own
# writes on any replica), a write remembers the version it was answered
# with, and "call" does neither. The one table the plumbing comes from.
_RPCS = {
    "Teach": "write",
    "Recognize": "read",
    "Correct": "write",
    "RecognizeScene": "read",
    # Its read's version is its frame's (scene.min_memory_version).
    "TrackFrame": "call",
    # Sightings are no part of the memory's versions.
    "FindObjects": "call",
    # Sessions live in the replica's RAM, outside the memory's versions.
    "ListSessions": "call",
    "GetSession": "call",
    "ListCategories": "read",
    "ListInstances": "read",
    "GetInstance": "read",
    "DeleteInstance": "write",
    "ForgetCategory": "write",
    "GetMemoryInfo": "call",
    "Backup": "call",
    # Tokens are no part of the memory's versions either.
    "AddToken": "call",
    "RevokeToken": "call",
    "ListTokens": "call",
    "ListAudit": "call",
    # The queue is no part of the memory's versions; an answer that
    # teaches is a write.
    "ListReview": "call",
    "GetReviewEntry": "call",
    "AnswerReview": "write",
}


class MemoryClient:
    """A robot's connection to objmem-server (see the module's text)."""

    def __init__(self, address: str = DEFAULT_ADDRESS, robot_id: Optional[str] = None,
                 timeout: float = 30.0, token: Optional[str] = None,
                 tls_ca: Optional[str] = None):
        """address: the server, or several replicas (see the module's
        text); robot_id: who the calls speak for without a token
        (default: default_robot_id()); timeout: each call's deadline in
        seconds; token: a bearer token (objmem-server token add; default
        $OBJMEM_TOKEN); tls_ca: the PEM file of the CA that signed the
        server's certificate (TLS), or None for plaintext (loopback only);
        a file that cannot be read raises OSError, an empty one
        ValueError, as the CLI's --tls-ca refuses them."""
        if robot_id is None:
            robot_id = default_robot_id()
        # A restarted server is found again within a second or two (gRPC's
        # default backoff grows to two minutes).
        options = [("grpc.lb_policy_name", "round_robin"),
                   ("grpc.initial_reconnect_backoff_ms", 100),
                   ("grpc.max_reconnect_backoff_ms", 1000),
                   ("grpc.max_send_message_length", 64 << 20),
                   ("grpc.max_receive_message_length", 64 << 20),
                   # A connection of each robot's own (as the C++ client):
                   # one robot's burst never queues on the wire in front of
                   # another robot's calls.
                   ("objmem.robot_id", robot_id)]
        if tls_ca:
            with open(tls_ca, "rb") as f:
                pem = f.read()
            if not pem:
                raise ValueError(f"tls_ca {tls_ca} cannot be read, or is empty")
            credentials = grpc.ssl_channel_credentials(root_certificates=pem)
            self._channel = grpc.secure_channel(address, credentials, options)
        else:
            self._channel = grpc.insecure_channel(address, options)
        self._stub = pb_grpc.PerceptualMemoryStub(self._channel)
        token = token if token is not None else os.environ.get("OBJMEM_TOKEN")
        self._metadata = (("x-robot-id", robot_id),)
        if token:
            self._metadata += (("authorization", "Bearer " + token),)
        self._timeout = timeout
        self.memory_version = 0  # the highest a write was answered with

    def close(self) -> None:
        """Closes the channel; the client is unusable afterwards."""
        self._channel.close()

    def __enter__(self) -> "MemoryClient":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _rpc(self, name: str, request):
        """One unary call of _RPCS: the read's min_memory_version, the
        write's answered version, the error as ObjmemError."""
        kind = _RPCS[name]
        if kind == "read" and self.memory_version > 0 and \
                not request.HasField("min_memory_version"):
            request.min_memory_version = self.memory_version
        try:
            response = getattr(self._stub, name)(
                request, metadata=self._metadata, timeout=self._timeout)
        except grpc.RpcError as error:
            raise ObjmemError(error.code(), error.details()) from None
        if kind == "write":
            self.memory_version = max(self.memory_version, response.memory_version)
        return response

    @staticmethod
    def cloud(points, rgb=b"") -> pb.PointCloud:
        """The wire form of a view: `points` is a sensor_msgs/PointCloud2
        message, an N×3 NumPy array, or a flat sequence of x y z floats;
        `rgb` (not with a PointCloud2) an N×3 uint8 NumPy array or bytes."""
        if hasattr(points, "point_step") and hasattr(points, "fields"):
            if len(rgb):
                raise ValueError("a PointCloud2 carries its own colour; give no rgb")
            header = getattr(points, "header", None)
            return pb.PointCloud(
                ros=pb.PointCloud2(
                    height=points.height, width=points.width,
                    fields=[pb.PointField(name=f.name, offset=f.offset, datatype=f.datatype,
                                          count=f.count) for f in points.fields],
                    is_bigendian=bool(points.is_bigendian), point_step=points.point_step,
                    row_step=points.row_step, data=bytes(points.data),
                    is_dense=bool(points.is_dense)),
                frame_id=getattr(header, "frame_id", "") or "")
        if hasattr(points, "reshape"):  # NumPy
            points = points.reshape(-1).astype("float32").tolist()
        if hasattr(rgb, "tobytes"):
            rgb = rgb.reshape(-1).astype("uint8").tobytes()
        return pb.PointCloud(xyz=points, rgb=bytes(rgb))

    def wait_until_serving(self, timeout: float = 30.0) -> None:
        """Returns once the server answers (it is UNAVAILABLE while it loads
        its memory); raises the last ObjmemError after `timeout` seconds."""
        until = time.monotonic() + timeout
        while True:
            try:
                self._rpc("GetMemoryInfo", pb.GetMemoryInfoRequest())
                return
            except ObjmemError as error:
                if error.code() != grpc.StatusCode.UNAVAILABLE or time.monotonic() >= until:
                    raise
            time.sleep(0.05)

    def teach(self, label: str, points, rgb=b"") -> int:
        """Stores a view under `label` (points and rgb as for cloud());
        returns the new instance's id."""
        request = pb.TeachRequest(label=label.encode("utf-8"), cloud=self.cloud(points, rgb))
        return self._rpc("Teach", request).instance_id

    def recognize(self, points, rgb=b"", top_k: Optional[int] = None) -> pb.RecognizeResponse:
        """The nearest known category (a RecognizeResponse: known, label,
        distance, neighbours, recognition_id); top_k None takes the
        server's default, one neighbour."""
        request = pb.RecognizeRequest(cloud=self.cloud(points, rgb), top_k=top_k)
        return self._rpc("Recognize", request)

    def recognize_stream(self, views: Iterable,
                         top_k: Optional[int] = None) -> Iterator[pb.RecognizeStreamResponse]:
        """A robot's perception loop over one stream: each of `views` (a
        (points, rgb) pair, or points alone) recognized in order. Yields a
        RecognizeStreamResponse per view, whose code and message are one
        view's error (the stream goes on)."""
        def requests():
            for view in views:
                points, rgb = view if isinstance(view, tuple) else (view, b"")
                request = pb.RecognizeRequest(cloud=self.cloud(points, rgb), top_k=top_k)
                if self.memory_version > 0:
                    request.min_memory_version = self.memory_version
                yield request
        try:
            yield from self._stub.RecognizeStream(requests(), metadata=self._metadata,
                                                  timeout=self._timeout)
        except grpc.RpcError as error:
            raise ObjmemError(error.code(), error.details()) from None

    def recognize_scene(self, points, rgb=b"", width: int = 0, height: int = 0,
                        top_k: Optional[int] = None, include_points: bool = False,
                        **options) -> pb.RecognizeSceneResponse:
        """Every object on the table of a whole frame, each recognized as
        recognize() of its points would be (a RecognizeSceneResponse).
        `points` as for teach; a PointCloud2 carries its own width and
        height, packed x y z take `width` and `height` for an organized
        frame. `options` are SceneOptions fields (up=(x, y, z),
        cluster_tolerance=0.02, ...); the others take the server's
        defaults."""
        scene_options = pb.SceneOptions()
        for name, value in options.items():
            if name == "up":
                scene_options.up.x, scene_options.up.y, scene_options.up.z = value
            else:
                setattr(scene_options, name, value)
        request = pb.RecognizeSceneRequest(
            cloud=self.cloud(points, rgb), width=width, height=height,
            options=scene_options, top_k=top_k, include_points=include_points)
        return self._rpc("RecognizeScene", request)

    def correct(self, label: str, recognition_id: Optional[str] = None, points=None,
                rgb=b"") -> int:
        """Stores a mistaken view under its true label: the view of an
        earlier answer (its recognition_id), or a view given again
        (points, rgb). Returns the new instance's id."""
        if (recognition_id is None) == (points is None):
            raise ValueError("give a recognition_id or points, not both")
        request = pb.CorrectRequest(label=label.encode("utf-8"))
        if recognition_id is not None:
            request.recognition_id = recognition_id
        else:
            request.cloud.CopyFrom(self.cloud(points, rgb))
        return self._rpc("Correct", request).instance_id

    def _track_request(self, session: str, points, rgb, width: int, height: int,
                       stamp: Optional[float], frame_id: str, camera_pose, fixed_frame: str,
                       top_k: Optional[int], tracking: Optional[dict],
                       options: dict) -> pb.TrackFrameRequest:
        request = pb.TrackFrameRequest(
            session=session, stamp=time.time() if stamp is None else stamp,
            frame_id=frame_id, fixed_frame=fixed_frame)
        if camera_pose is not None:
            (px, py, pz), (qx, qy, qz, qw) = camera_pose
            request.camera_pose.position.x, request.camera_pose.position.y, \
                request.camera_pose.position.z = px, py, pz
            request.camera_pose.orientation.x, request.camera_pose.orientation.y, \
                request.camera_pose.orientation.z, request.camera_pose.orientation.w = \
                qx, qy, qz, qw
        scene = request.scene
        scene.cloud.CopyFrom(self.cloud(points, rgb))
        scene.width, scene.height = width, height
        if top_k is not None:
            scene.top_k = top_k
        for name, value in options.items():
            if name == "up":
                scene.options.up.x, scene.options.up.y, scene.options.up.z = value
            else:
                setattr(scene.options, name, value)
        for name, value in (tracking or {}).items():
            setattr(request.options, name, value)
        if self.memory_version > 0:
            scene.min_memory_version = self.memory_version
        return request

    def track_frame(self, session: str, points, rgb=b"", width: int = 0, height: int = 0,
                    stamp: Optional[float] = None, frame_id: str = "", camera_pose=None,
                    fixed_frame: str = "", top_k: Optional[int] = None,
                    tracking: Optional[dict] = None, **options) -> pb.TrackFrameResponse:
        """One frame of the tracking session `session` (opened by its first
        frame, for this robot): every object of the frame with its
        track_id, state, fused_label, confidence and votes (a
        TrackFrameResponse). The frame as for recognize_scene(); `stamp` in
        seconds (default: now); `camera_pose` ((x, y, z), (qx, qy, qz, qw))
        in `fixed_frame`, on every frame of a session or none; `tracking`
        the session's TrackingOptions fields (its first frame only, e.g.
        {"confirm_frames": 2}); `options` SceneOptions fields."""
        request = self._track_request(session, points, rgb, width, height, stamp, frame_id,
                                      camera_pose, fixed_frame, top_k, tracking, options)
        return self._rpc("TrackFrame", request)

    def track_scenes(self, session: str, frames: Iterable,
                     tracking: Optional[dict] = None) -> Iterator[pb.TrackFrameResponse]:
        """A camera's frames over one stream (TrackScenes), one session for
        the stream's life: each of `frames` a dict of track_frame()'s
        arguments but the session (points, rgb, width, height, stamp,
        camera_pose, ...). Yields a TrackFrameResponse per frame, whose code
        and message are that frame's error (the stream goes on)."""
        def requests():
            first = True
            for frame in frames:
                frame = dict(frame)
                options = {k: frame.pop(k) for k in list(frame)
                           if k not in ("points", "rgb", "width", "height", "stamp",
                                        "frame_id", "camera_pose", "fixed_frame", "top_k")}
                yield self._track_request(
                    session if first else "", frame["points"], frame.get("rgb", b""),
                    frame.get("width", 0), frame.get("height", 0), frame.get("stamp"),
                    frame.get("frame_id", ""), frame.get("camera_pose"),
                    frame.get("fixed_frame", ""), frame.get("top_k"),
                    tracking if first else None, options)
                first = False
        try:
            yield from self._stub.TrackScenes(requests(), metadata=self._metadata,
                                              timeout=self._timeout)
        except grpc.RpcError as error:
            raise ObjmemError(error.code(), error.details()) from None

    def correct_track(self, label: str, session: str, track_id: int,
                      views: Optional[int] = None, robot_id: str = "") -> list:
        """Teaches a tracked object: up to `views` of its views (default:
        the server's, 5), unlike one another, stored under `label` in one
        write; from the session's next frame the track says `label`. The
        session is this client's robot's, or `robot_id`'s (a person
        watching another robot's camera). Returns the new instances' ids."""
        request = pb.CorrectRequest(label=label.encode("utf-8"),
                                    track=pb.TrackViews(session=session, track_id=track_id,
                                                        views=views, robot_id=robot_id))
        return list(self._rpc("Correct", request).instance_ids)

    def list_sessions(self, robot_id: str = "") -> List[pb.SessionInfo]:
        """The tracking sessions open on the replica this client reaches
        (sessions live in its RAM), the latest frame first; only
        `robot_id`'s when given."""
        request = pb.ListSessionsRequest(robot_id=robot_id)
        return list(self._rpc("ListSessions", request).sessions)

    def get_session(self, session: str, robot_id: str = "", include_cloud: bool = False,
                    after_frame: Optional[int] = None) -> pb.GetSessionResponse:
        """A session's latest frame as its robot was answered (`latest`,
        absent unless newer than `after_frame`), and with `include_cloud`
        its points (kept from the first such call on, while asked again
        within 10 s). The session is this client's robot's, or
        `robot_id`'s."""
        request = pb.GetSessionRequest(robot_id=robot_id, session=session,
                                       include_cloud=include_cloud, after_frame=after_frame)
        return self._rpc("GetSession", request)

    def find_objects(self, label: str = "", robot_id: str = "", frame: str = "",
                     since: float = 0, until: float = 0,
                     limit: int = 0) -> List[pb.Sighting]:
        """Where objects were last seen by any robot's tracks, newest first:
        each a Sighting (label, confidence, position and boxes in `frame`,
        robot_id, session, track_id, first_seen and last_seen in the
        server's unix seconds). Empty arguments match all; `since` and
        `until` bound last_seen; `limit` 0 is the server's 20."""
        request = pb.FindObjectsRequest(label=label, robot_id=robot_id, frame=frame,
                                        since=since, until=until, limit=limit)
        return list(self._rpc("FindObjects", request).sightings)

    def categories(self) -> dict:
        """Each category's name and its number of instances."""
        response = self._rpc("ListCategories", pb.ListCategoriesRequest())
        return {c.name: c.instance_count for c in response.categories}

    def list_categories(self) -> pb.ListCategoriesResponse:
        """The categories with their counts and the robots that taught them."""
        return self._rpc("ListCategories", pb.ListCategoriesRequest())

    def list_instances(self, category: Optional[str] = None, robot_id: Optional[str] = None,
                       page_size: int = 0, page_token: str = "") -> pb.ListInstancesResponse:
        """One page of stored instances (oldest first), optionally of one
        category or robot; next_page_token continues it ("" at the end)."""
        request = pb.ListInstancesRequest(page_size=page_size, page_token=page_token,
                                          robot_id=robot_id or "")
        if category is not None:
            request.category = category.encode("utf-8")
        return self._rpc("ListInstances", request)

    def instances(self, category: Optional[str] = None,
                  robot_id: Optional[str] = None) -> Iterator[pb.Instance]:
        """Every stored instance (of one category or robot), page after page."""
        token = ""
        while True:
            page = self.list_instances(category, robot_id, page_token=token)
            yield from page.instances
            token = page.next_page_token
            if not token:
                return

    def get_instance(self, instance_id: int, include_cloud: bool = False) -> pb.Instance:
        """One instance: its label, provenance and descriptors, and its
        stored view with include_cloud."""
        request = pb.GetInstanceRequest(instance_id=instance_id, include_cloud=include_cloud)
        return self._rpc("GetInstance", request)

    def delete_instance(self, instance_id: int) -> None:
        """Deletes one instance (admin role where tokens are on)."""
        self._rpc("DeleteInstance", pb.DeleteInstanceRequest(instance_id=instance_id))

    def forget_category(self, name: str) -> int:
        """Deletes every instance of a category; returns how many."""
        request = pb.ForgetCategoryRequest(name=name.encode("utf-8"))
        return self._rpc("ForgetCategory", request).deleted_count

    def info(self) -> pb.GetMemoryInfoResponse:
        """The server's configuration, limits, size and memory version."""
        return self._rpc("GetMemoryInfo", pb.GetMemoryInfoRequest())

    def backup(self, destination: str) -> pb.BackupResponse:
        """A copy of the server's database at `destination`, a path on the
        server's machine (admin role)."""
        return self._rpc("Backup", pb.BackupRequest(destination=destination))

    def add_token(self, robot_id: str, role: str,
                  expires_in_seconds: int = 0,
                  max_calls_in_flight: Optional[int] = None,
                  max_calls_per_second: Optional[float] = None
                  ) -> pb.AddTokenResponse:
        """A new bearer token for the robot (admin role), refused
        `expires_in_seconds` from now (0: never), with its own limits on
        the robot's share of the server in place of the server's
        --max-calls-in-flight and --max-calls-per-second (None: the
        server's; 0: no limit): `.token` is its secret, returned this once;
        `.info` its row (robot_id, role, created, last used and expires in
        unix microseconds, sha256_prefix, and the limits it sets)."""
        request = pb.AddTokenRequest(
            robot_id=robot_id, role=role, expires_in_seconds=expires_in_seconds)
        if max_calls_in_flight is not None:
            request.max_calls_in_flight = max_calls_in_flight
        if max_calls_per_second is not None:
            request.max_calls_per_second = max_calls_per_second
        return self._rpc("AddToken", request)

    def revoke_token(self, robot_id: str) -> int:
        """Revokes every token of the robot (admin role); how many."""
        return self._rpc("RevokeToken",
                         pb.RevokeTokenRequest(robot_id=robot_id)).revoked_count

    def list_tokens(self) -> List[pb.TokenInfo]:
        """The memory's tokens (admin role), never their secrets."""
        return list(self._rpc("ListTokens", pb.ListTokensRequest()).tokens)

    def audit(self, robot_id: str = "", since_unix_micros: int = 0,
              before_id: int = 0, limit: int = 0) -> List[pb.AuditEntry]:
        """Who changed the memory and its tokens, newest first (admin role
        where tokens are on). Each entry has its action (teach, correct,
        delete, forget, add-token, revoke-token, redescribe), robot_id and
        token_id (the sha256_prefix of the token it came with), replica_id,
        unix_micros, target (the category, or the robot whose token
        changed), instance_id, count, role and memory_version. Only
        `robot_id`'s when given, made at or after `since_unix_micros`, with
        ids below `before_id` (to page back), at most `limit` (0: 100, at
        most 1000)."""
        request = pb.ListAuditRequest(robot_id=robot_id,
                                      since_unix_micros=since_unix_micros,
                                      before_id=before_id, limit=limit)
        return list(self._rpc("ListAudit", request).entries)

    def review(self, answered: bool = False, limit: int = 0) -> List[pb.ReviewEntry]:
        """The review queue: the fleet's least certain answers, most useful
        first (answered=True: the answered ones, latest answer first), at
        most `limit` (0: 20, at most 100). Each entry has its entry_id,
        robot_id, unix_micros, reason (small-margin, unknown), usefulness
        (0 to 1), label (the answer given), neighbours and point_count; once
        answered, its action (confirm, correct, skip), answered_label,
        answered_robot_id, answered_token_id and instance_id."""
        request = pb.ListReviewRequest(answered=answered, limit=limit)
        return list(self._rpc("ListReview", request).entries)

    def review_entry(self, entry_id: int) -> pb.ReviewEntry:
        """One entry of the review queue with its view (.cloud)."""
        return self._rpc("GetReviewEntry", pb.GetReviewEntryRequest(entry_id=entry_id))

    def answer_review(self, entry_id: int, action: str, label: str = "") -> int:
        """Answers an entry (teacher role): action "confirm" (the answer was
        right), "correct" (it was not: `label` is the true category) or
        "skip". A confirm or correct teaches the entry's view and returns
        the instance stored (0 for a skip). Another reviewer's answer first
        is FAILED_PRECONDITION naming who answered."""
        # The proto's own names, lower case and without their prefix.
        name = "REVIEW_ACTION_" + action.upper()
        if (action != action.lower() or action == "unspecified"
                or name not in pb.ReviewAction.keys()):
            raise ValueError(f"action is {action!r}; it must be confirm, correct or skip")
        request = pb.AnswerReviewRequest(entry_id=entry_id, action=pb.ReviewAction.Value(name),
                                         label=label.encode())
        return self._rpc("AnswerReview", request).instance_id
