# The programs: objmem (one file per verb) and objmem-server, the one
# mapping from flags to RecognitionOptions (and to SceneOptions) that both
# use, and the one from
# the server's option fields to its flags (server_flag_names).
add_library(objmem_recognition_flags recognition_flags.cc scene_flags.cc
  server_flag_names.cc)
objmem_room(objmem_recognition_flags cli)
target_link_libraries(objmem_recognition_flags
  PUBLIC objmem_recognition objmem_scene CLI11::CLI11
  PRIVATE absl::strings)

add_executable(objmem
  credential_options.cc
  describe_command.cc
  evaluate_command.cc
  evaluation_fields.cc
  lighting_evaluation_command.cc
  load_command.cc
  memory_commands.cc
  objmem_main.cc
  offline_evaluation_command.cc
  plot_script.cc
  scene_evaluation_command.cc
)
target_link_libraries(objmem PRIVATE objmem_recognition_flags objmem_client
  objmem_evaluation objmem_cloud_io objmem_memory objmem_http
  nlohmann_json::nlohmann_json absl::strings)
# The plotting script is in ../share/objmem from the binary, as installed
# (plot_script.cc finds it there).
set_target_properties(objmem PROPERTIES RUNTIME_OUTPUT_DIRECTORY
  ${PROJECT_BINARY_DIR}/client)

add_executable(objmem-server objmem_server_main.cc)
target_link_libraries(objmem-server PRIVATE objmem_server
  objmem_recognition_flags spdlog::spdlog CLI11::CLI11)
set_target_properties(objmem-server PROPERTIES RUNTIME_OUTPUT_DIRECTORY
  ${PROJECT_BINARY_DIR}/server)
configure_file(${PROJECT_SOURCE_DIR}/client/python/plot_results.py
  ${PROJECT_BINARY_DIR}/share/objmem/plot_results.py COPYONLY)
