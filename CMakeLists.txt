cmake_minimum_required(VERSION 3.25)
project(objmem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(OBJMEM_BUILD_TESTS "Build the test suite" ON)
option(OBJMEM_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)

# Warnings stay at zero. -ffp-contract=off keeps float arithmetic exactly as
# written (no fused multiply-add), which the GOOD reference conformance needs.
add_compile_options(-Wall -Wextra -Wpedantic -ffp-contract=off)

# Sanitizer builds of everything (deploy/sanitize.sh): "address,undefined"
# or "thread". Any report fails the run.
set(OBJMEM_SANITIZE "" CACHE STRING
    "Sanitizers to build with: address,undefined or thread (empty: none)")
# libFuzzer builds (deploy/fuzz.sh, clang only): everything instrumented for
# coverage, ASan and UBSan; the targets in tests/fuzz.
option(OBJMEM_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(OBJMEM_FUZZ)
  set(OBJMEM_SANITIZE "address,undefined,fuzzer-no-link")
endif()
if(OBJMEM_SANITIZE)
  add_compile_options(-fsanitize=${OBJMEM_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${OBJMEM_SANITIZE})
  # Under ASan, Eigen stops trusting glibc's malloc alignment and frees
  # through its own header-offset scheme, while Debian's libpcl (built
  # without ASan) allocates with plain malloc: PCL clouds freed in our code
  # would then be reported as overflows. Keep Eigen's production choice.
  if(OBJMEM_SANITIZE MATCHES "address")
    add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  endif()
endif()

# The dataset the tests and benchmarks read. OBJMEM_DATASET overrides it at run time.
set(OBJMEM_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
    "Folder holding datasets/ and golden/ (read-only, never copied into the repo)")

find_package(Threads REQUIRED)
find_package(absl REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(spdlog REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
# PCL is used through its libraries directly: its CMake package drags in VTK
# (and MPI) for visualization, which objmem never uses.
find_path(PCL_INCLUDE_DIR pcl/point_types.h PATH_SUFFIXES pcl-1.13 REQUIRED)
foreach(component common io features search kdtree octree)
  find_library(PCL_${component}_LIBRARY pcl_${component} REQUIRED)
  list(APPEND PCL_LIBRARIES ${PCL_${component}_LIBRARY})
endforeach()
set(PCL_INCLUDE_DIRS ${PCL_INCLUDE_DIR})

# Layers, each depending downward only:
#   recognition  the science: GOOD, colour constancy, distances, perceptual memory (PCL, Eigen)
#   storage      SQLite persistence of the memory
#   proto        objmem.v1 API
#   server       objmem-server, the thin gRPC adapter
#   client       the client library and the objmem CLI
add_subdirectory(recognition)
add_subdirectory(storage)
add_subdirectory(proto)
add_subdirectory(server)
add_subdirectory(client)

if(OBJMEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OBJMEM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
