# The HTTP front door of a real objmem-server: the JSON API, its errors,
# tokens and TLS, spoken to with cpp-httplib's client.
objmem_test(http_api_test http_api_test.cc)
target_link_libraries(http_api_test PRIVATE objmem_server_test_support
  objmem_cloud_io absl::strings nlohmann_json::nlohmann_json PkgConfig::HTTPLIB)
target_compile_definitions(http_api_test PRIVATE
  OBJMEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The status mapping and the JSON bodies' mapping on their own, no server.
objmem_test(http_status_test http_status_test.cc objmem_http)
objmem_test(json_api_test json_api_test.cc objmem_http)
objmem_test(cross_site_guard_test cross_site_guard_test.cc objmem_http)
