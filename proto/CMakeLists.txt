# The objmem.v1 API: generated C++ messages and gRPC stubs.
set(OBJMEM_PROTO ${CMAKE_CURRENT_SOURCE_DIR}/objmem/v1/perceptual_memory.proto)
set(OBJMEM_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR})
set(OBJMEM_PROTO_SOURCES
  ${OBJMEM_PROTO_OUT}/objmem/v1/perceptual_memory.pb.cc
  ${OBJMEM_PROTO_OUT}/objmem/v1/perceptual_memory.pb.h
  ${OBJMEM_PROTO_OUT}/objmem/v1/perceptual_memory.grpc.pb.cc
  ${OBJMEM_PROTO_OUT}/objmem/v1/perceptual_memory.grpc.pb.h)
find_program(GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
add_custom_command(
  OUTPUT ${OBJMEM_PROTO_SOURCES}
  COMMAND protobuf::protoc
    --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
    --cpp_out=${OBJMEM_PROTO_OUT}
    --grpc_out=${OBJMEM_PROTO_OUT}
    --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN}
    ${OBJMEM_PROTO}
  DEPENDS ${OBJMEM_PROTO}
  COMMENT "Generating objmem.v1 C++ and gRPC code")

add_library(objmem_proto ${OBJMEM_PROTO_SOURCES})
target_include_directories(objmem_proto SYSTEM PUBLIC ${OBJMEM_PROTO_OUT})
target_link_libraries(objmem_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
# Generated code is not ours to warn about.
target_compile_options(objmem_proto PRIVATE -w)
