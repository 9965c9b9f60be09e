find_package(GTest REQUIRED)
include(GoogleTest)

# Where the tests find the full dataset and the golden GOOD output.
add_library(objmem_test_support fault_proxy.cc point_cloud2_encoding.cc
  postgres_server.cc
  test_data.cc)
objmem_room(objmem_test_support tests)
target_compile_definitions(objmem_test_support PRIVATE
  OBJMEM_SHARED_DIR="${OBJMEM_SHARED_DIR}"
  OBJMEM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_link_libraries(objmem_test_support PUBLIC objmem_cloud objmem_cloud_io
  GTest::gtest PRIVATE objmem_recognition)

# objmem_test(NAME SOURCE [SHIPPED | SHIPPED_CHECKS] [LOCK RESOURCE]
# LIBRARIES...): a
# GoogleTest binary linking the rooms it tests (and only those: the rooms'
# include roots follow links). Tests holding the same LOCK never run at once
# (ctest's RESOURCE_LOCK) and start first (COST), so that their chain runs
# beside everything else rather than after it.
#
# Without OBJMEM_BUILD_UNIT_SUITES only the SHIPPED binaries are built and
# registered: those whose checks need the shipped build (gcc at -O3). A
# SHIPPED_CHECKS binary is built there too but registers only the checks
# its folder adds for that pass with add_test (those the sanitizer pass
# leaves out: deploy/sanitize.sh says which); its own tests run in the
# sanitizer pass, so that each runs once. The others stay targets
# (EXCLUDE_FROM_ALL), so that what configures them still does.
#
# A test's own source compiles at -O1 in the Release build: the code it tests
# lives in the rooms' libraries, built at the product's -O3 (an inline
# function both use may be linked from either copy), and without
# -ffast-math or contraction (-ffp-contract=off) every optimization level
# computes the same floats. -O1 compiles a test's source about a quarter
# faster (BENCHMARKS.md, "the cold CI run from a fresh machine").
function(objmem_test name source)
  cmake_parse_arguments(ARG "SHIPPED;SHIPPED_CHECKS" "LOCK" "" ${ARGN})
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O1>)
  target_link_libraries(${name} PRIVATE objmem_test_support GTest::gtest_main
    ${ARG_UNPARSED_ARGUMENTS})
  if(NOT OBJMEM_BUILD_UNIT_SUITES AND NOT ARG_SHIPPED)
    if(NOT ARG_SHIPPED_CHECKS)
      set_target_properties(${name} PROPERTIES EXCLUDE_FROM_ALL ON)
    endif()
  elseif(ARG_LOCK)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
      PROPERTIES RESOURCE_LOCK ${ARG_LOCK} COST 1000)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# One folder per room, as the source tree.
add_subdirectory(recognition)
add_subdirectory(scene)
add_subdirectory(memory)
add_subdirectory(tracking)
add_subdirectory(cloud_io)
add_subdirectory(client)
add_subdirectory(evaluation)
add_subdirectory(storage)
add_subdirectory(server)
add_subdirectory(http)
add_subdirectory(cli)
if(OBJMEM_BUILD_OUTSIDE_SUITES)
  add_subdirectory(python)
  add_subdirectory(console)
  add_subdirectory(ros)
  add_subdirectory(packaging)
endif()
if(OBJMEM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

add_test(NAME clang_format COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_format.sh)

# The layers hold: a room cannot include a header of a room it does not
# link (and can include one it does, so the check itself is live). The test
# preprocesses with each room's real include directories, as CMake computes
# them from the target and everything it links, written here at generation.
set(OBJMEM_ROOM_TARGETS objmem_recognition objmem_scene objmem_memory
  objmem_tracking objmem_cloud_io
  objmem_client objmem_evaluation objmem_storage objmem_http objmem_server)
# The ROS bridge, a program over the client alone, where it is built.
if(TARGET objmem-bridge)
  list(APPEND OBJMEM_ROOM_TARGETS objmem-bridge)
endif()
set(OBJMEM_ROOM_INCLUDES "")
foreach(target ${OBJMEM_ROOM_TARGETS})
  string(APPEND OBJMEM_ROOM_INCLUDES
    "${target} $<JOIN:$<TARGET_PROPERTY:${target},INCLUDE_DIRECTORIES>, >\n")
endforeach()
file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/room_includes.txt
  CONTENT "${OBJMEM_ROOM_INCLUDES}")
add_test(NAME layers_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layers_test.sh
  ${CMAKE_CXX_COMPILER} ${PROJECT_BINARY_DIR}/room_includes.txt)

objmem_test(fault_proxy_test fault_proxy_test.cc)
