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
# The suites that drive objmem-server from outside, as separate processes:
# the browser, ROS, Python and packaging tests, the replicas over one
# PostgreSQL, the network faults and the kill -9 storm. The sanitizer build
# leaves them out (deploy/sanitize.sh says why), so it does not compile them.
option(OBJMEM_BUILD_OUTSIDE_SUITES
  "Build the suites that drive objmem-server from outside" ON)
# The unit suites: the GoogleTest binaries of the rooms, but for those
# marked SHIPPED (tests/CMakeLists.txt). The test command (deploy/test.sh)
# builds them in the sanitizer pass only, where each runs once under ASan
# and UBSan; the Release pass builds and runs what needs the shipped build.
option(OBJMEM_BUILD_UNIT_SUITES "Build the rooms' unit suites" ON)

# Warnings stay at zero. -ffp-contract=off keeps float arithmetic exactly as
# written (no fused multiply-add), which the GOOD reference conformance needs.
add_compile_options(-Wall -Wextra -Wpedantic -ffp-contract=off)
# The test command (deploy/test.sh, so CI) builds with -Werror in both
# compilers: a warning fails the run. Off for deploy/main.sh, so a user's
# newer compiler with new warnings still builds the server.
option(OBJMEM_WERROR "Treat every warning as an error" OFF)
if(OBJMEM_WERROR)
  add_compile_options(-Werror)
endif()

# Sanitizer builds of everything (deploy/sanitize.sh): "address,undefined"
# or "thread". Any report fails the run.
set(OBJMEM_SANITIZE "" CACHE STRING
    "Sanitizers to build with: address,undefined or thread (empty: none)")
# The clang sanitizer build (deploy/sanitize.sh asan, deploy/fuzz.sh):
# everything instrumented for ASan, UBSan and libFuzzer's coverage, so one
# build runs the test suite and the fuzz targets of tests/fuzz.
option(OBJMEM_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(OBJMEM_FUZZ)
  set(OBJMEM_SANITIZE "address,undefined,fuzzer-no-link")
endif()
if(OBJMEM_SANITIZE)
  # A report needs file:line for each frame, not variables' locations: line
  # tables only (clang's -gline-tables-only, GCC's -g1; after the build
  # type's -g, so they win) make the sanitizer builds faster to compile and
  # link, which the CI time needs.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    add_compile_options(-gline-tables-only)
  else()
    add_compile_options(-g1)
  endif()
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

# ccache (Debian's package) for every build: a second build of the same
# sources is mostly cache hits, in any build folder and from a clone in any
# folder (paths below the checkout are hashed relative to it, and the
# working directory is left out of debug builds' hashes).
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(OBJMEM_CCACHE ${CMAKE_COMMAND} -E env
      CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1 ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${OBJMEM_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${OBJMEM_CCACHE})
endif()

# lld (Debian's package) links in a third of ld's time, and linking is a
# third of a cold build here: used wherever the compiler can.
include(CheckLinkerFlag)
check_linker_flag(CXX -fuse-ld=lld OBJMEM_HAVE_LLD)
if(OBJMEM_HAVE_LLD)
  add_link_options(-fuse-ld=lld)
endif()

include(GNUInstallDirs)
find_package(Threads REQUIRED)
find_package(absl REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(PostgreSQL REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(spdlog REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
# PCL is used through its libraries directly: its CMake package drags in VTK
# (and MPI) for visualization, which objmem never uses.
find_path(PCL_INCLUDE_DIR pcl/point_types.h PATH_SUFFIXES pcl-1.13 REQUIRED)
foreach(component common features search kdtree octree filters
    sample_consensus segmentation surface)
  find_library(PCL_${component}_LIBRARY pcl_${component} REQUIRED)
  list(APPEND PCL_LIBRARIES ${PCL_${component}_LIBRARY})
endforeach()
# PCL's file I/O is objmem's readers' oracle in the tests only
# (cloud_file_conformance_test); objmem reads files itself (cloud_io).
find_library(PCL_io_LIBRARY pcl_io REQUIRED)
set(PCL_INCLUDE_DIRS ${PCL_INCLUDE_DIR})
# Debian's libpcl is built as C++14, where Eigen gives PCL's clouds (and
# Eigen's own aligned types) a class operator new and delete; in C++17 and
# later Eigen leaves them out and relies on aligned new. A cloud that PCL
# allocates and a shared_ptr instantiated here frees (the supervoxels'
# voxel clouds do) would then be malloc'ed by PCL's operator and released by
# the global delete: a mismatch AddressSanitizer reports. Every translation
# unit keeps PCL's choice, so that both sides use the same operators.
add_compile_definitions(EIGEN_HAS_CXX17_OVERALIGN=0)

# The rooms, each a folder and one library target, depending downward only
# (docs/ARCHITECTURE.md):
#   cloud        the plain point cloud type (header only, no dependencies)
#   recognition  the science: GOOD, colour constancy, distances, ESF/VFH, options (PCL, Eigen)
#   scene        a whole frame cut into its table and objects (PCL segmentation)
#   memory       the perceptual memory and its search
#   cloud_io     .pcd and .ply files and PointCloud2 layouts (no PCL)
#   proto        the objmem.v1 API, generated
#   client       the client library: proto and the plain cloud only
#   evaluation   the paper's evaluations: simulated teacher, cross-validation, agents
#   storage      a memory and its tokens, durable in SQLite or PostgreSQL
#   http         the HTTP front door: console, JSON API (a gateway to gRPC), /metrics
#   server       the gRPC service over memory and storage
#   cli          the objmem and objmem-server programs and their flags
#
# A room's headers are reachable only through its target: the folder is
# linked into an include root of its own in the build tree, and that root is
# the target's only include directory. So a file can include another room's
# header only when its target links that room (tests/layers_test.sh checks
# that a forbidden include fails).
function(objmem_room target folder)
  set(root ${PROJECT_BINARY_DIR}/rooms/${folder})
  file(MAKE_DIRECTORY ${root})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${root}/${folder} SYMBOLIC)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    target_include_directories(${target} INTERFACE $<BUILD_INTERFACE:${root}>)
  else()
    target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${root}>)
  endif()
endfunction()

add_subdirectory(cloud)
add_subdirectory(recognition)
add_subdirectory(scene)
add_subdirectory(memory)
add_subdirectory(tracking)
add_subdirectory(cloud_io)
add_subdirectory(proto)
add_subdirectory(client)
add_subdirectory(evaluation)
add_subdirectory(storage)
add_subdirectory(http)
add_subdirectory(server)
add_subdirectory(cli)

# What `cmake --install` puts where, the CMake package and pkg-config file
# of the client library, and the Debian packages built from them
# (deploy/package.sh).
include(cmake/packaging.cmake)

if(OBJMEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OBJMEM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
