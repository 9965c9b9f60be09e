# The gRPC service over the memory and storage: a thin adapter (admission,
# conversions, status mapping) plus the machinery of a server (write
# pipeline, recognition batcher and cache, metrics).
add_library(objmem_server
  applied_version.cc
  audit_keeper.cc
  auth.cc
  blocking_executor.cc
  call_log.cc
  correct_forwarder.cc
  fair_queue.cc
  log_follower.cc
  objmem_server.cc
  perceptual_memory_service.cc
  proto_conversion.cc
  recognition_batcher.cc
  recognition_cache.cc
  review_collector.cc
  robot_admission.cc
  scene_recognizer.cc
  server_metrics.cc
  sighting_recorder.cc
  tracking_sessions.cc
  write_pipeline.cc
)
objmem_room(objmem_server server)
# Its sources share the gRPC, protobuf and Abseil inline code: compiled in
# batches (BENCHMARKS.md, "The command line's sources in batches").
set_target_properties(objmem_server PROPERTIES UNITY_BUILD ON
  UNITY_BUILD_BATCH_SIZE 5)
target_link_libraries(objmem_server
  PUBLIC objmem_memory objmem_scene objmem_storage objmem_proto
    objmem_scene_options_proto objmem_tracking objmem_tracking_options_proto
    objmem_http
    gRPC::grpc++ absl::flat_hash_map absl::int128
  PRIVATE objmem_cloud_io gRPC::grpc++_reflection spdlog::spdlog absl::strings
    absl::synchronization
    OpenSSL::Crypto)
