# The example program against a live server; and it links no PCL, Eigen or
# SQLite.
add_test(NAME teach_and_recognize_example
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/teach_and_recognize_test.sh
  $<TARGET_FILE:teach_and_recognize> $<TARGET_FILE:objmem-server>)
