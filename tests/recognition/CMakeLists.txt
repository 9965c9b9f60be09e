objmem_test(cloud_validation_test cloud_validation_test.cc objmem_recognition)
# The HSV histograms' checks over the colour cube (the centred, uniform and
# noise-floor models) are checks of values, which the sanitizer pass leaves
# out: the shipped build's pass runs them alone. The golden GOOD output is
# matched by the shipped build (and under the sanitizers).
objmem_test(color_descriptor_test color_descriptor_test.cc SHIPPED_CHECKS
  objmem_recognition)
if(NOT OBJMEM_BUILD_UNIT_SUITES)
  add_test(NAME color_descriptor_test_hsv_cube COMMAND color_descriptor_test
    --gtest_filter=ColorModelTest.HsvHistogramCellsMatchTheirDefinitionAcrossTheCube:UniformHistogramTest.HsvCellsMatchTheirDefinitionOverTheCube:NoiseFloorHistogramTest.HsvCellsMatchTheirDefinitionOverTheCube)
endif()
objmem_test(distance_function_test distance_function_test.cc objmem_recognition)
objmem_test(good_descriptor_test good_descriptor_test.cc objmem_recognition
  Eigen3::Eigen)
objmem_test(good_descriptor_conformance_test
  good_descriptor_conformance_test.cc SHIPPED objmem_recognition)
objmem_test(shape_descriptor_test shape_descriptor_test.cc objmem_recognition)
objmem_test(recognition_options_test recognition_options_test.cc
  nlohmann_json::nlohmann_json
  objmem_recognition)
