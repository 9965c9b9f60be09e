"""objmem: the Python client of objmem-server, a networked perceptual memory
for open-ended 3D object recognition.

    from objmem import MemoryClient
    client = MemoryClient()            # 127.0.0.1:50051, as this host
    client = MemoryClient("robot-server:50051", robot_id="arm-1")
    client.teach("cup", xyz, rgb)
    answer = client.recognize(xyz, rgb, top_k=3)

objmem.v1 holds the generated messages and stubs of the objmem.v1 API
(perceptual_memory_pb2, perceptual_memory_pb2_grpc), built from the one
proto/objmem/v1/perceptual_memory.proto when the package is built.
"""

from objmem.client import DEFAULT_ADDRESS, MemoryClient, ObjmemError, default_robot_id

__all__ = ["DEFAULT_ADDRESS", "MemoryClient", "ObjmemError", "default_robot_id"]
