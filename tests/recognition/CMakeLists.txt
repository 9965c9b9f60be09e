objmem_test(cloud_validation_test cloud_validation_test.cc objmem_recognition)
# The HSV histogram's check of every colour of the cube is a check of
# values, which the sanitizer pass leaves out: the shipped build's pass runs
# it alone. The golden GOOD output is matched by the shipped build (and
# under the sanitizers).
objmem_test(color_descriptor_test color_descriptor_test.cc SHIPPED_CHECKS
  objmem_recognition)
if(NOT OBJMEM_BUILD_UNIT_SUITES)
  add_test(NAME color_descriptor_test_hsv_cube COMMAND color_descriptor_test
    --gtest_filter=ColorModelTest.HsvHistogramCellsMatchTheirDefinitionAcrossTheCube)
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
