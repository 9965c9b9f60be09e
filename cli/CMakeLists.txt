# The programs, one file per verb:
#   objmem         the robot's and operator's CLI: the memory, scene, load
#                  and admin verbs; the client library, the wire and cloud
#                  files only, never PCL or SQLite (the objmem-client package)
#   objmem-lab     the paper's evaluations and local descriptions, which run
#                  the science (the objmem-lab package)
#   objmem-server  the server
# and the one mapping from flags to SceneOptions (scene_flags) and to
# RecognitionOptions (recognition_flags) they share, with the one from the
# server's option fields to its flags (server_flag_names).
add_library(objmem_scene_flags scene_flags.cc)
objmem_room(objmem_scene_flags cli)
target_link_libraries(objmem_scene_flags
  PUBLIC objmem_scene_options CLI11::CLI11 absl::statusor
  PRIVATE absl::strings)

add_library(objmem_tracking_flags tracking_flags.cc)
objmem_room(objmem_tracking_flags cli)
target_link_libraries(objmem_tracking_flags
  PUBLIC objmem_tracker_options CLI11::CLI11 absl::statusor
  PRIVATE absl::strings)

add_library(objmem_recognition_flags recognition_flags.cc
  server_flag_names.cc)
objmem_room(objmem_recognition_flags cli)
target_link_libraries(objmem_recognition_flags
  PUBLIC objmem_recognition CLI11::CLI11
  PRIVATE absl::strings)

# --server's credentials, for every verb that calls a server.
add_library(objmem_credential_options credential_options.cc)
objmem_room(objmem_credential_options cli)
target_link_libraries(objmem_credential_options PUBLIC objmem_client
  CLI11::CLI11)

add_executable(objmem
  admin_commands.cc
  load_command.cc
  memory_commands.cc
  objmem_main.cc
  review_commands.cc
  track_commands.cc
)
target_link_libraries(objmem PRIVATE objmem_scene_flags objmem_scene_options_proto
  objmem_tracking_flags objmem_tracking_options_proto
  objmem_credential_options objmem_client objmem_cloud_io objmem_json_mapping
  objmem_search_parameters objmem_worker_pool objmem_build_info
  nlohmann_json::nlohmann_json absl::strings)

add_executable(objmem-lab
  describe_command.cc
  evaluate_command.cc
  evaluation_fields.cc
  lighting_evaluation_command.cc
  objmem_lab_main.cc
  offline_evaluation_command.cc
  plot_script.cc
  review_evaluation_command.cc
  scene_evaluation_command.cc
  tracking_evaluation_command.cc
)
target_link_libraries(objmem-lab PRIVATE objmem_recognition_flags
  objmem_scene_flags objmem_tracking_flags objmem_credential_options objmem_client
  objmem_evaluation objmem_cloud_io objmem_memory
  nlohmann_json::nlohmann_json absl::strings)
# The verbs' sources each compile the same inline code (CLI11's, the JSON
# library's, the client's gRPC and protobuf): compiled in batches, each
# binary compiles it a few times, not once per verb (BENCHMARKS.md, "The
# command line's sources in batches").
set_target_properties(objmem objmem-lab PROPERTIES UNITY_BUILD ON
  UNITY_BUILD_BATCH_SIZE 4)
# Both in client/ of the build, as installed side by side; the plotting
# script is in ../share/objmem from objmem-lab (plot_script.cc finds it).
set_target_properties(objmem objmem-lab PROPERTIES RUNTIME_OUTPUT_DIRECTORY
  ${PROJECT_BINARY_DIR}/client)

add_executable(objmem-server objmem_server_main.cc)
target_link_libraries(objmem-server PRIVATE objmem_server
  objmem_recognition_flags objmem_scene_flags objmem_tracking_flags
  spdlog::spdlog CLI11::CLI11)
set_target_properties(objmem-server PROPERTIES RUNTIME_OUTPUT_DIRECTORY
  ${PROJECT_BINARY_DIR}/server)
configure_file(${PROJECT_SOURCE_DIR}/client/python/plot_results.py
  ${PROJECT_BINARY_DIR}/share/objmem/plot_results.py COPYONLY)
