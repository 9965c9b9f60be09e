
# The gRPC adapter over recognition and storage.
add_library(objmem_server
  metrics_http_server.cc
  objmem_server.cc
  perceptual_memory_service.cc
  proto_conversion.cc
  recognition_cache.cc
  server_metrics.cc
  status_conversion.cc
  write_pipeline.cc
)
target_include_directories(objmem_server PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(objmem_server PRIVATE OBJMEM_VERSION="${PROJECT_VERSION}")
target_link_libraries(objmem_server
  PUBLIC objmem_recognition objmem_storage objmem_proto gRPC::grpc++
  PRIVATE gRPC::grpc++_reflection spdlog::spdlog absl::strings)

add_executable(objmem-server objmem_server_main.cc)
target_link_libraries(objmem-server PRIVATE objmem_server spdlog::spdlog CLI11::CLI11)
