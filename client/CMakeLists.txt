# The C++ client library: typed calls over the objmem.v1 stubs. It needs
# the generated code, gRPC and the plain cloud only: no PCL, Eigen or
# SQLite.
add_library(objmem_client memory_client.cc)
objmem_room(objmem_client client)
target_link_libraries(objmem_client PUBLIC objmem_proto objmem_cloud
  absl::status absl::statusor gRPC::grpc++)
# The name the installed CMake package gives it (cmake/packaging.cmake).
add_library(objmem::client ALIAS objmem_client)

# The Python client package in the build (${PROJECT_BINARY_DIR}/python):
# its hand-written modules beside the objmem.v1 stubs proto/ generates, the
# package pip builds from client/python.
foreach(module __init__ client)
  configure_file(python/objmem/${module}.py
    ${PROJECT_BINARY_DIR}/python/objmem/${module}.py COPYONLY)
endforeach()

add_subdirectory(examples)
add_subdirectory(ros)
