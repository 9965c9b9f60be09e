objmem_test(simulated_teacher_test simulated_teacher_test.cc objmem_evaluation
  absl::strings)
target_sources(simulated_teacher_test PRIVATE review_evaluation_test.cc)
objmem_test(cross_validation_test cross_validation_test.cc objmem_evaluation)
objmem_test(lighting_test lighting_test.cc objmem_evaluation)
objmem_test(scene_evaluation_test scene_evaluation_test.cc SHIPPED_CHECKS
  objmem_evaluation objmem_cloud_io)
# Split and merged objects with split_touching against the Euclidean path
# over rendered scenes: a check of values at scale, which the shipped
# build's pass runs (LCCP and the memory's judgement of its parts under the
# sanitizers in this binary's real-frame test and table_top_segmentation_test).
if(NOT OBJMEM_BUILD_UNIT_SUITES)
  add_test(NAME scene_evaluation_test_split_touching
    COMMAND scene_evaluation_test
    --gtest_filter=SceneEvaluationTest.SplitTouchingFindsTouchingObjectsApart)
  set_tests_properties(scene_evaluation_test_split_touching PROPERTIES
    SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endif()
objmem_test(tracking_metrics_test tracking_metrics_test.cc objmem_evaluation)
objmem_test(tracking_evaluation_test tracking_evaluation_test.cc SHIPPED_CHECKS
  objmem_evaluation)
# Every scenario's MOTA, IDF1 and switches, and the same frames tracked
# beside a memory taught from scenes: checks of values at scale, which the
# shipped build's pass runs (the tracker under the sanitizers in
# tracker_test, tracking_sessions_test and this binary's other tests, a
# memory taught from scenes in evaluate_command_test's tracking run).
if(NOT OBJMEM_BUILD_UNIT_SUITES)
  add_test(NAME tracking_evaluation_test_scenarios
    COMMAND tracking_evaluation_test
    --gtest_filter=TrackingEvaluationTest.EveryScenarioIsTrackedAndMeasured:TrackingEvaluationTest.AMemoryTaughtFromScenesTracksTheSameFrames)
  set_tests_properties(tracking_evaluation_test_scenarios PROPERTIES
    SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endif()
