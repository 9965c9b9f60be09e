objmem_test(describe_command_test describe_command_test.cc)
target_link_libraries(describe_command_test PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(describe_command_test PRIVATE
  OBJMEM_CLI_BINARY="$<TARGET_FILE:objmem>")
add_dependencies(describe_command_test objmem)

objmem_test(evaluate_command_test evaluate_command_test.cc)
target_link_libraries(evaluate_command_test PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(evaluate_command_test PRIVATE
  OBJMEM_CLI_BINARY="$<TARGET_FILE:objmem>")
add_dependencies(evaluate_command_test objmem)
