# The plain point cloud every room passes around: header only, no
# dependencies, so the client library can use it without PCL.
add_library(objmem_cloud INTERFACE)
objmem_room(objmem_cloud cloud)
