# Debian's interpreter: python3-grpcio and python3-protobuf are installed for
# it (another python3 earlier on PATH, e.g. pyenv's, would not see them).
find_program(OBJMEM_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME python_client_test
  COMMAND ${OBJMEM_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/client_test.py)
set_tests_properties(python_client_test PROPERTIES ENVIRONMENT
  "PYTHONPATH=${PROJECT_BINARY_DIR}/python;OBJMEM_SERVER_BINARY=$<TARGET_FILE:objmem-server>;PYTHONDONTWRITEBYTECODE=1")
