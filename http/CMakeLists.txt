# The HTTP front door: the operator's console (embedded files), a JSON API
# that is a gateway to the gRPC service over an in-process channel, and
# Prometheus's /metrics. cpp-httplib does the HTTP.
# GLOBAL: the tests speak HTTP with it too.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)

# The console's files become byte arrays in the binary: objmem-server serves
# them with nothing to install beside it.
set(OBJMEM_CONSOLE_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/console/index.html
  ${CMAKE_CURRENT_SOURCE_DIR}/console/console.css
  ${CMAKE_CURRENT_SOURCE_DIR}/console/console.js
  ${CMAKE_CURRENT_SOURCE_DIR}/console/api.js
  ${CMAKE_CURRENT_SOURCE_DIR}/console/overview.js
  ${CMAKE_CURRENT_SOURCE_DIR}/console/instances.js
  ${CMAKE_CURRENT_SOURCE_DIR}/console/point_view.js
  ${CMAKE_CURRENT_SOURCE_DIR}/console/recognize.js
  ${CMAKE_CURRENT_SOURCE_DIR}/console/scene.js
  ${CMAKE_CURRENT_SOURCE_DIR}/console/tokens.js
  ${CMAKE_CURRENT_SOURCE_DIR}/console/audit.js
  ${CMAKE_CURRENT_SOURCE_DIR}/console/review.js
  ${CMAKE_CURRENT_SOURCE_DIR}/console/tracks.js
  ${CMAKE_CURRENT_SOURCE_DIR}/console/live.js)
set(OBJMEM_CONSOLE_ASSETS ${CMAKE_CURRENT_BINARY_DIR}/console_assets.cc)
# A command line keeps no CMake list: the files travel joined by '|'.
string(REPLACE ";" "|" OBJMEM_CONSOLE_FILE_LIST "${OBJMEM_CONSOLE_FILES}")
add_custom_command(
  OUTPUT ${OBJMEM_CONSOLE_ASSETS}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${OBJMEM_CONSOLE_ASSETS}
    -DFILES=${OBJMEM_CONSOLE_FILE_LIST}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_console.cmake
  DEPENDS ${OBJMEM_CONSOLE_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_console.cmake
  COMMENT "Embedding the console's files"
  VERBATIM)

# The API's JSON (json_mapping.h) alone, which the robot's CLI prints.
add_library(objmem_json_mapping json_mapping.cc)
objmem_room(objmem_json_mapping http)
target_link_libraries(objmem_json_mapping
  PUBLIC objmem_proto objmem_cloud absl::status absl::statusor
    nlohmann_json::nlohmann_json
  PRIVATE objmem_cloud_io absl::strings absl::time)

add_library(objmem_http
  cross_site_guard.cc
  http_gateway.cc
  http_status.cc
  json_api.cc
  ${OBJMEM_CONSOLE_ASSETS}
)
objmem_room(objmem_http http)
target_link_libraries(objmem_http
  PUBLIC objmem_proto objmem_cloud objmem_json_mapping absl::status
    absl::statusor gRPC::grpc++ nlohmann_json::nlohmann_json
  PRIVATE objmem_cloud_io PkgConfig::HTTPLIB absl::strings spdlog::spdlog)
