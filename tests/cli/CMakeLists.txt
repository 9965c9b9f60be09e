objmem_test(describe_command_test describe_command_test.cc
  nlohmann_json::nlohmann_json)
objmem_test(evaluate_command_test evaluate_command_test.cc
  nlohmann_json::nlohmann_json)
objmem_test(recognition_flags_test recognition_flags_test.cc
  objmem_recognition_flags)
foreach(test describe_command_test evaluate_command_test)
  target_compile_definitions(${test} PRIVATE
    OBJMEM_LAB_BINARY="$<TARGET_FILE:objmem-lab>")
  add_dependencies(${test} objmem-lab)
endforeach()
objmem_test(server_flag_names_test server_flag_names_test.cc
  objmem_recognition_flags)
objmem_test(scene_flags_test scene_flags_test.cc objmem_scene_flags)
