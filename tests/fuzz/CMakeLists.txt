# libFuzzer targets (deploy/fuzz.sh builds them with clang and runs them);
# the seeds are in corpus/.
foreach(fuzzer request_fuzzer cloud_file_fuzzer http_request_fuzzer
    scene_fuzzer tracking_fuzzer)
  add_executable(${fuzzer} ${fuzzer}.cc)
  target_link_options(${fuzzer} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(request_fuzzer PRIVATE objmem_server)
target_link_libraries(cloud_file_fuzzer PRIVATE objmem_cloud_io)
target_link_libraries(http_request_fuzzer PRIVATE objmem_server
  nlohmann_json::nlohmann_json spdlog::spdlog)
target_link_libraries(scene_fuzzer PRIVATE objmem_server)
target_link_libraries(tracking_fuzzer PRIVATE objmem_server)
