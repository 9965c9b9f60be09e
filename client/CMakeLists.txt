find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

# The objmem CLI.
add_executable(objmem
  describe_command.cc
  objmem_main.cc
)
target_include_directories(objmem PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(objmem PRIVATE objmem_recognition CLI11::CLI11
  nlohmann_json::nlohmann_json)
