
# The C++ client library: typed calls over the objmem.v1 stubs.
add_library(objmem_client memory_client.cc memory_server_agent.cc)
target_include_directories(objmem_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(objmem_client PUBLIC objmem_proto objmem_recognition
  absl::status absl::statusor gRPC::grpc++)

# The objmem CLI.
add_executable(objmem
  credential_options.cc
  describe_command.cc
  evaluate_command.cc
  evaluation_dataset.cc
  load_command.cc
  memory_commands.cc
  objmem_main.cc
  offline_evaluation_command.cc
)
target_link_libraries(objmem PRIVATE objmem_client objmem_recognition CLI11::CLI11
  nlohmann_json::nlohmann_json absl::strings)
target_compile_definitions(objmem PRIVATE
  OBJMEM_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/python/plot_results.py")
