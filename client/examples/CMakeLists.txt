# Programs a newcomer copies first. Each links the client library only.
# In objmem's build they use its objmem_client; on their own (cmake -S
# client/examples, CMAKE_PREFIX_PATH naming an installed objmem) they find
# the installed CMake package, as a robot's own project does.
cmake_minimum_required(VERSION 3.25)
project(objmem_examples LANGUAGES CXX)
if(NOT TARGET objmem::client)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  find_package(objmem CONFIG REQUIRED)
endif()

add_executable(teach_and_recognize teach_and_recognize.cc)
target_link_libraries(teach_and_recognize PRIVATE objmem::client)
