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

Failed calls raise grpc.RpcError with the server's status code and message.
"""

import os
import re
import socket

import grpc

from objmem.v1 import perceptual_memory_pb2 as pb
from objmem.v1 import perceptual_memory_pb2_grpc as pb_grpc


# Where objmem-server listens unless told (its --listen default).
DEFAULT_ADDRESS = "127.0.0.1:50051"


def default_robot_id():
    """This machine's host name as a robot id (x-robot-id's characters:
    letters, digits and . _ : -), or "python" when it has none."""
    return re.sub(r"[^A-Za-z0-9._:-]", ".", socket.gethostname()) or "python"


class MemoryClient:
    def __init__(self, address=DEFAULT_ADDRESS, robot_id=None, timeout=30.0, token=None,
                 tls_ca=None):
        """address: the server, or several replicas (see the module's
        text); robot_id: who the calls speak for without a token
        (default: default_robot_id()); token: a bearer token
        (objmem-server token add; default $OBJMEM_TOKEN); tls_ca: the PEM
        file of the CA that signed the server's certificate (TLS), or None
        for plaintext (loopback only)."""
        if robot_id is None:
            robot_id = default_robot_id()
        # A restarted server is found again within a second or two (gRPC's
        # default backoff grows to two minutes).
        options = [("grpc.lb_policy_name", "round_robin"),
                   ("grpc.initial_reconnect_backoff_ms", 100),
                   ("grpc.max_reconnect_backoff_ms", 1000)]
        if tls_ca:
            with open(tls_ca, "rb") as f:
                credentials = grpc.ssl_channel_credentials(root_certificates=f.read())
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

    def close(self):
        self._channel.close()

    def _call(self, method, request):
        return method(request, metadata=self._metadata, timeout=self._timeout)

    @staticmethod
    def cloud(points, rgb=b""):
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

    def _wrote(self, response):
        self.memory_version = max(self.memory_version, response.memory_version)
        return response

    def _read_version(self):
        return self.memory_version if self.memory_version > 0 else None

    def teach(self, label, points, rgb=b""):
        request = pb.TeachRequest(label=label.encode("utf-8"), cloud=self.cloud(points, rgb))
        return self._wrote(self._call(self._stub.Teach, request)).instance_id

    def recognize(self, points, rgb=b"", top_k=None):
        """The nearest known category (a RecognizeResponse); top_k None
        takes the server's default, one neighbour."""
        request = pb.RecognizeRequest(
            cloud=self.cloud(points, rgb), top_k=top_k, min_memory_version=self._read_version()
        )
        return self._call(self._stub.Recognize, request)

    def recognize_scene(self, points, rgb=b"", width=0, height=0, top_k=None,
                        include_points=False, **options):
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
            options=scene_options, top_k=top_k, include_points=include_points,
            min_memory_version=self._read_version())
        return self._call(self._stub.RecognizeScene, request)

    def correct(self, label, recognition_id):
        request = pb.CorrectRequest(label=label.encode("utf-8"), recognition_id=recognition_id)
        return self._wrote(self._call(self._stub.Correct, request)).instance_id

    def categories(self):
        request = pb.ListCategoriesRequest(min_memory_version=self._read_version())
        response = self._call(self._stub.ListCategories, request)
        return {c.name: c.instance_count for c in response.categories}

    def info(self):
        return self._call(self._stub.GetMemoryInfo, pb.GetMemoryInfoRequest())
