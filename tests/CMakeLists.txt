find_package(GTest REQUIRED)
include(GoogleTest)

# A test's own code (its source, and the support libraries below) compiles
# at -O1 in the Release build: the code it tests lives in the rooms'
# libraries, built at the product's -O3 (an inline function both use may be
# linked from either copy), and without -ffast-math or contraction
# (-ffp-contract=off) every optimization level computes the same floats.
# -O1 compiles a test's source about a quarter faster (BENCHMARKS.md, "the
# cold CI run from a fresh machine"). In the sanitizer builds it compiles at
# -O0, and without libFuzzer's coverage (the fuzz targets' coverage comes
# from the rooms they link, not from the tests): the rooms' libraries stay
# at the -O1 AddressSanitizer's documentation advises, and a test's own
# source, where the time goes to instrumenting gRPC's, GoogleTest's and the
# protos' templates rather than to running them, compiles in about half
# the time (BENCHMARKS.md, "Issue 42 §6: the sanitizer build's tests").
# Every test there takes -pthread, which the precompiled header below needs
# of all that share it.
if(OBJMEM_SANITIZE)
  set(OBJMEM_TEST_CODE_OPTIONS -O0 -pthread)
  if(OBJMEM_SANITIZE MATCHES "fuzzer-no-link")
    list(APPEND OBJMEM_TEST_CODE_OPTIONS -fno-sanitize=fuzzer-no-link)
  endif()
else()
  set(OBJMEM_TEST_CODE_OPTIONS $<$<CONFIG:Release>:-O1>)
endif()
function(objmem_test_code target)
  target_compile_options(${target} PRIVATE ${OBJMEM_TEST_CODE_OPTIONS})
endfunction()

# In clang's sanitizer build (the test command's), every test binary also
# shares one precompiled header of what most of them include, parsed once
# instead of in each source. Clang uses it beside the macros a test defines
# of its own (GCC's would be refused for them, so its builds go without);
# none of its headers includes cpp-httplib or PCL, whose macros the tests
# set differently. A Release build of the unit suites (deploy/build.sh all)
# compiles every test without it, so an include a test lacks still fails
# there.
if(OBJMEM_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # Its own target, compiled as the tests are, over include roots that reach
  # every header in it.
  add_library(objmem_test_headers OBJECT test_headers.cc)
  objmem_test_code(objmem_test_headers)
  target_link_libraries(objmem_test_headers PRIVATE
    objmem_server_test_support nlohmann_json::nlohmann_json)
  target_precompile_headers(objmem_test_headers PRIVATE
    <gtest/gtest.h> <algorithm> <atomic> <chrono> <cmath> <filesystem>
    <fstream> <map> <random> <string> <thread> <vector> <grpcpp/grpcpp.h>
    <nlohmann/json.hpp> [["absl/status/statusor.h"]]
    [["absl/strings/str_cat.h"]] [["objmem/v1/perceptual_memory.grpc.pb.h"]]
    [["client/memory_client.h"]] [["server/objmem_server.h"]]
    [["tests/server/server_test_support.h"]] [["tests/test_data.h"]])
endif()

# Where the tests find the full dataset and the golden GOOD output.
add_library(objmem_test_support fault_proxy.cc point_cloud2_encoding.cc
  postgres_server.cc
  test_data.cc)
objmem_room(objmem_test_support tests)
objmem_test_code(objmem_test_support)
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
function(objmem_test name source)
  cmake_parse_arguments(ARG "SHIPPED;SHIPPED_CHECKS" "LOCK" "" ${ARGN})
  add_executable(${name} ${source})
  objmem_test_code(${name})
  if(TARGET objmem_test_headers)
    target_precompile_headers(${name} REUSE_FROM objmem_test_headers)
  endif()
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
add_test(NAME shell_pipelines COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_scripts.sh)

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
