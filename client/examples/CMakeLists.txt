# Programs a newcomer copies first. Each links the client library only.
add_executable(teach_and_recognize teach_and_recognize.cc)
target_link_libraries(teach_and_recognize PRIVATE objmem_client)
