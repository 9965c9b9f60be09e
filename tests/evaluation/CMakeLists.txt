objmem_test(simulated_teacher_test simulated_teacher_test.cc objmem_evaluation
  absl::strings)
target_sources(simulated_teacher_test PRIVATE review_evaluation_test.cc)
objmem_test(cross_validation_test cross_validation_test.cc objmem_evaluation)
objmem_test(lighting_test lighting_test.cc objmem_evaluation)
objmem_test(scene_evaluation_test scene_evaluation_test.cc objmem_evaluation
  objmem_cloud_io)
objmem_test(tracking_metrics_test tracking_metrics_test.cc objmem_evaluation)
objmem_test(tracking_evaluation_test tracking_evaluation_test.cc SHIPPED_CHECKS
  objmem_evaluation)
# Every scenario's MOTA, IDF1 and switches: a check of values at scale, which
# the shipped build's pass runs (the tracker under the sanitizers in
# tracker_test, tracking_sessions_test and this binary's other tests).
if(NOT OBJMEM_BUILD_UNIT_SUITES)
  add_test(NAME tracking_evaluation_test_scenarios
    COMMAND tracking_evaluation_test
    --gtest_filter=TrackingEvaluationTest.EveryScenarioIsTrackedAndMeasured)
  set_tests_properties(tracking_evaluation_test_scenarios PROPERTIES
    SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endif()
