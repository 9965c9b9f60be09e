# The C++ client library: typed calls over the objmem.v1 stubs. It needs
# the generated code, gRPC and the plain cloud only: no PCL, Eigen or
# SQLite.
add_library(objmem_client memory_client.cc)
objmem_room(objmem_client client)
target_link_libraries(objmem_client PUBLIC objmem_proto objmem_cloud
  absl::status absl::statusor gRPC::grpc++)

add_subdirectory(examples)
add_subdirectory(ros)
