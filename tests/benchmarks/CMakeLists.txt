find_package(benchmark REQUIRED)

# Built by default, never part of the test run (no add_test).
add_executable(recognition_benchmark recognition_benchmark.cc)
target_link_libraries(recognition_benchmark PRIVATE objmem_test_support objmem_memory
  benchmark::benchmark absl::strings)

# What tracking adds to a frame (Tracker::Update).
add_executable(tracking_benchmark tracking_benchmark.cc)
target_link_libraries(tracking_benchmark PRIVATE objmem_test_support
  objmem_tracking benchmark::benchmark)

# The machine's own pauses of a busy thread (no objmem code).
add_executable(clock_gaps clock_gaps.cc)
target_link_libraries(clock_gaps PRIVATE Threads::Threads)

# objmem's search beside FAISS IndexFlat L1 (Debian's libfaiss-dev ships a
# static library that needs OpenMP, BLAS and LAPACK).
find_library(FAISS_LIBRARY NAMES libfaiss.a faiss REQUIRED)
find_package(OpenMP REQUIRED)
find_package(BLAS REQUIRED)
find_package(LAPACK REQUIRED)
add_executable(search_benchmark search_benchmark.cc)
target_link_libraries(search_benchmark PRIVATE objmem_test_support objmem_memory
  benchmark::benchmark absl::strings ${FAISS_LIBRARY} OpenMP::OpenMP_CXX
  ${LAPACK_LIBRARIES} ${BLAS_LIBRARIES})

# Replicas on a real PostgreSQL: propagation and start-up (starts its own).
add_executable(replica_benchmark replica_benchmark.cc)
target_link_libraries(replica_benchmark PRIVATE objmem_server_test_support
  absl::strings)
target_compile_definitions(replica_benchmark PRIVATE
  OBJMEM_SERVER_BINARY="$<TARGET_FILE:objmem-server>")
add_dependencies(replica_benchmark objmem-server)

# A request's cloud from the wire: packed arrays beside ROS's PointCloud2.
# The in-process server the benchmarks call over loopback.
add_library(objmem_benchmark_server benchmark_server.cc)
target_link_libraries(objmem_benchmark_server PUBLIC objmem_test_support
  objmem_server objmem_client PRIVATE objmem_cloud_io absl::strings)

add_executable(wire_benchmark wire_benchmark.cc)
target_link_libraries(wire_benchmark PRIVATE objmem_server_test_support
  objmem_benchmark_server benchmark::benchmark absl::strings)

# A scene's cost: the table-top pipeline beside PCL's tutorial and
# organized demo, RecognizeScene on a real server, RSS over 10,000 scenes.
add_executable(scene_benchmark scene_benchmark.cc scene_frames.cc)
target_include_directories(scene_benchmark SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(scene_benchmark PRIVATE objmem_server_test_support
  objmem_benchmark_server objmem_evaluation objmem_scene benchmark::benchmark
  absl::strings Eigen3::Eigen ${PCL_LIBRARIES})

# The robot's CLI from the shell: start-up, and a VGA recognize-scene of
# several frames against a server with 1,000 instances (issue 42 §5).
add_executable(cli_benchmark cli_benchmark.cc)
target_include_directories(cli_benchmark SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(cli_benchmark PRIVATE objmem_benchmark_server
  objmem_evaluation benchmark::benchmark Eigen3::Eigen ${PCL_io_LIBRARY}
  ${PCL_common_LIBRARY})
target_compile_definitions(cli_benchmark PRIVATE
  OBJMEM_CLI_BINARY="$<TARGET_FILE:objmem>"
  OBJMEM_LAB_BINARY="$<TARGET_FILE:objmem-lab>")
add_dependencies(cli_benchmark objmem objmem-lab)

# Issue 23 §4's long run: a hundred SIGKILLs of random replicas and five
# database crashes under a storm, then every acknowledged write checked on
# every replica (a gtest, run by hand: it takes minutes).
add_executable(kill_storm kill_storm.cc)
target_link_libraries(kill_storm PRIVATE objmem_replica_cluster
  GTest::gtest_main)
add_dependencies(kill_storm objmem-server)
