add_library(objmem_server_test_support server_test_support.cc)
objmem_test_code(objmem_server_test_support)
target_link_libraries(objmem_server_test_support PUBLIC objmem_test_support
  objmem_server objmem_client)
target_compile_definitions(objmem_server_test_support PRIVATE
  OBJMEM_SERVER_BINARY="$<TARGET_FILE:objmem-server>")

# The in-process server, and its review queue (in one binary: one link).
objmem_test(objmem_server_test objmem_server_test.cc)
target_sources(objmem_server_test PRIVATE review_test.cc)
target_link_libraries(objmem_server_test PRIVATE objmem_server_test_support
  absl::strings absl::synchronization)

objmem_test(server_process_test server_process_test.cc)
target_link_libraries(server_process_test PRIVATE objmem_server_test_support
  absl::strings nlohmann_json::nlohmann_json)
target_compile_definitions(server_process_test PRIVATE
  OBJMEM_SERVER_BINARY="$<TARGET_FILE:objmem-server>"
  OBJMEM_CLI_BINARY="$<TARGET_FILE:objmem>"
  OBJMEM_LAB_BINARY="$<TARGET_FILE:objmem-lab>"
  OBJMEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  OBJMEM_PROJECT_VERSION="${PROJECT_VERSION}")
add_dependencies(server_process_test objmem objmem-lab objmem-server)
add_dependencies(objmem_server_test objmem-server)

objmem_test(recognition_cache_test recognition_cache_test.cc objmem_server)

objmem_test(recognition_batcher_test recognition_batcher_test.cc objmem_server
  absl::strings)

objmem_test(write_pipeline_test write_pipeline_test.cc objmem_server
  absl::strings)

objmem_test(auth_unit_test auth_unit_test.cc objmem_server)
target_sources(auth_unit_test PRIVATE audit_keeper_test.cc
  fair_queue_test.cc review_collector_test.cc robot_admission_test.cc)

objmem_test(applied_version_test applied_version_test.cc objmem_server)

objmem_test(correct_forwarder_test correct_forwarder_test.cc objmem_server
  objmem_client absl::strings)

objmem_test(transport_security_test transport_security_test.cc objmem_proto)

objmem_test(server_metrics_test server_metrics_test.cc)
target_link_libraries(server_metrics_test PRIVATE objmem_server_test_support
  objmem_evaluation absl::strings PkgConfig::HTTPLIB)

objmem_test(storage_faults_test storage_faults_test.cc)
target_link_libraries(storage_faults_test PRIVATE objmem_server_test_support
  objmem_storage absl::strings)
add_dependencies(storage_faults_test objmem-server)

objmem_test(backup_test backup_test.cc)
target_link_libraries(backup_test PRIVATE objmem_server_test_support
  absl::strings)
target_compile_definitions(backup_test PRIVATE
  OBJMEM_CLI_BINARY="$<TARGET_FILE:objmem>")
add_dependencies(backup_test objmem objmem-server)

objmem_test(auth_test auth_test.cc)
target_link_libraries(auth_test PRIVATE objmem_server_test_support
  objmem_evaluation absl::strings)
target_compile_definitions(auth_test PRIVATE
  OBJMEM_SERVER_BINARY="$<TARGET_FILE:objmem-server>"
  OBJMEM_CLI_BINARY="$<TARGET_FILE:objmem>"
  OBJMEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(auth_test objmem objmem-server)

# Replicas over one PostgreSQL, the robots that storm them, and the check
# that they agree: the replication and network fault tests' and the kill
# storm benchmark's, built only for what links it.
add_library(objmem_replica_cluster EXCLUDE_FROM_ALL replica_cluster.cc)
objmem_test_code(objmem_replica_cluster)
target_link_libraries(objmem_replica_cluster PUBLIC objmem_server_test_support
  PRIVATE absl::strings)

# The suites of OBJMEM_BUILD_OUTSIDE_SUITES here: the kill -9 storm, and the
# replicas over one PostgreSQL.
if(OBJMEM_BUILD_OUTSIDE_SUITES)
  objmem_test(crash_storm_test crash_storm_test.cc SHIPPED)
  target_link_libraries(crash_storm_test PRIVATE objmem_server_test_support
    absl::strings SQLite::SQLite3)
  add_dependencies(crash_storm_test objmem-server)

  # The suites that storm a shared PostgreSQL with many writes: one at a
  # time, so that two storms' fsyncs on one disk do not stall each other's
  # commits past their deadlines.
  objmem_test(replication_test replication_test.cc SHIPPED
    LOCK database_storm)
  target_link_libraries(replication_test PRIVATE objmem_replica_cluster
    absl::strings)
  target_compile_definitions(replication_test PRIVATE
    OBJMEM_SERVER_BINARY="$<TARGET_FILE:objmem-server>")
  add_dependencies(replication_test objmem-server)

  objmem_test(network_faults_test network_faults_test.cc SHIPPED
    LOCK database_storm)
  target_link_libraries(network_faults_test PRIVATE objmem_replica_cluster
    absl::strings)
  add_dependencies(network_faults_test objmem-server)
endif()

objmem_test(scene_recognition_test scene_recognition_test.cc)
target_link_libraries(scene_recognition_test PRIVATE
  objmem_server_test_support objmem_evaluation objmem_scene absl::strings)

# The sessions' threads and the recorder of their sightings, in one
# binary (deploy/sanitize.sh tsan runs it).
objmem_test(tracking_sessions_threads_test tracking_sessions_threads_test.cc
  objmem_server_test_support objmem_evaluation absl::strings)
target_sources(tracking_sessions_threads_test PRIVATE sighting_recorder_test.cc)
objmem_test(tracking_sessions_test tracking_sessions_test.cc)
target_link_libraries(tracking_sessions_test PRIVATE
  objmem_server_test_support objmem_evaluation absl::strings)

objmem_test(proto_conversion_test proto_conversion_test.cc objmem_server)
