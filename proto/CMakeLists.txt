# The objmem.v1 API (and the standard health protocol its clients use):
# generated C++ messages and gRPC stubs.
find_program(GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
set(OBJMEM_PROTOS objmem/v1/perceptual_memory grpc/health/v1/health)
set(OBJMEM_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR})
set(OBJMEM_PROTO_SOURCES)
foreach(proto ${OBJMEM_PROTOS})
  set(outputs
    ${OBJMEM_PROTO_OUT}/${proto}.pb.cc ${OBJMEM_PROTO_OUT}/${proto}.pb.h
    ${OBJMEM_PROTO_OUT}/${proto}.grpc.pb.cc ${OBJMEM_PROTO_OUT}/${proto}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND protobuf::protoc
      --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
      --cpp_out=${OBJMEM_PROTO_OUT}
      --grpc_out=${OBJMEM_PROTO_OUT}
      --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN}
      ${CMAKE_CURRENT_SOURCE_DIR}/${proto}.proto
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${proto}.proto
    COMMENT "Generating C++ and gRPC code for ${proto}.proto")
  list(APPEND OBJMEM_PROTO_SOURCES ${outputs})
endforeach()

add_library(objmem_proto ${OBJMEM_PROTO_SOURCES} objmem/transport_security.cc)
target_include_directories(objmem_proto SYSTEM PUBLIC
  $<BUILD_INTERFACE:${OBJMEM_PROTO_OUT}>)
# Hand-written code of this layer (objmem/loopback_address.h,
# objmem/cloud_proto.h, objmem/status_conversion.h,
# objmem/transport_security.h).
target_include_directories(objmem_proto PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(objmem_proto
  PUBLIC protobuf::libprotobuf gRPC::grpc++ objmem_cloud absl::status
  PRIVATE absl::strings)
# Generated code is not ours to warn about.
target_compile_options(objmem_proto PRIVATE -w)

# SceneOptions on the wire, for the server and the robot's CLI both (a part
# of its own: it needs the scene options' table, nothing else of scene).
add_library(objmem_scene_options_proto objmem/scene_options_proto.cc)
target_link_libraries(objmem_scene_options_proto
  PUBLIC objmem_proto objmem_scene_options)
# And TrackingOptions, the same way.
add_library(objmem_tracking_options_proto objmem/tracking_options_proto.cc)
target_link_libraries(objmem_tracking_options_proto
  PUBLIC objmem_proto objmem_tracker_options)

# The Python client's generated modules (python3-grpcio, grpc_python_plugin),
# into the build's objmem package (${PROJECT_BINARY_DIR}/python/objmem, as
# pip installs it: client/python). Only objmem.v1: a generated grpc/health
# package would shadow grpcio's own.
find_program(GRPC_PYTHON_PLUGIN grpc_python_plugin REQUIRED)
set(OBJMEM_PYTHON_OUT ${PROJECT_BINARY_DIR}/python)
set(OBJMEM_PYTHON_SOURCES
  ${OBJMEM_PYTHON_OUT}/objmem/v1/__init__.py
  ${OBJMEM_PYTHON_OUT}/objmem/v1/perceptual_memory_pb2.py
  ${OBJMEM_PYTHON_OUT}/objmem/v1/perceptual_memory_pb2_grpc.py)
add_custom_command(
  OUTPUT ${OBJMEM_PYTHON_SOURCES}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${OBJMEM_PYTHON_OUT}/objmem/v1
  COMMAND ${CMAKE_COMMAND} -E touch ${OBJMEM_PYTHON_OUT}/objmem/v1/__init__.py
  COMMAND protobuf::protoc
    --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
    --python_out=${OBJMEM_PYTHON_OUT}
    --grpc_out=${OBJMEM_PYTHON_OUT}
    --plugin=protoc-gen-grpc=${GRPC_PYTHON_PLUGIN}
    ${CMAKE_CURRENT_SOURCE_DIR}/objmem/v1/perceptual_memory.proto
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/objmem/v1/perceptual_memory.proto
  COMMENT "Generating the Python client modules")
add_custom_target(objmem_python_proto ALL DEPENDS ${OBJMEM_PYTHON_SOURCES})
