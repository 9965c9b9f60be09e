objmem_test(describe_command_test describe_command_test.cc
  nlohmann_json::nlohmann_json)
objmem_test(evaluate_command_test evaluate_command_test.cc SHIPPED_CHECKS
  nlohmann_json::nlohmann_json)
# Found, merged and recognized over 100 scenes, and the simulated reviewers
# over the restaurant set: checks of values at scale,
# which the shipped build's pass runs (the scene evaluation's code runs
# under the sanitizers in scene_evaluation_test and the command's other
# tests).
if(NOT OBJMEM_BUILD_UNIT_SUITES)
  add_test(NAME evaluate_command_test_scenes COMMAND evaluate_command_test
    --gtest_filter=EvaluateCommandTest.ScenesFindAndRecognizeTheObjectsOnTheTable:EvaluateCommandTest.ReviewedAnswersFromTheQueueAreWorthMoreThanRandom)
  set_tests_properties(evaluate_command_test_scenes PROPERTIES
    SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endif()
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
