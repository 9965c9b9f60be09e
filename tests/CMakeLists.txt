find_package(GTest REQUIRED)
include(GoogleTest)

# Where the tests find the full dataset and the golden GOOD output.
add_library(objmem_test_support test_data.cc)
target_include_directories(objmem_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(objmem_test_support PRIVATE
  OBJMEM_SHARED_DIR="${OBJMEM_SHARED_DIR}"
  OBJMEM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_link_libraries(objmem_test_support PUBLIC objmem_recognition GTest::gtest)

function(objmem_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE objmem_test_support GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(recognition)
add_subdirectory(client)
add_subdirectory(server)
add_subdirectory(python)
if(OBJMEM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

add_test(NAME clang_format COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_format.sh)
