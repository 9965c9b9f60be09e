# Installed, not built: cmake --install and the C++ client package, the
# pip-installed Python client, the Debian packages (deploy/package.sh).
add_test(NAME install_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR}
  ${PROJECT_SOURCE_DIR})
add_test(NAME python_package_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/python_package_test.sh
  ${PROJECT_SOURCE_DIR} $<TARGET_FILE:objmem-server>)
add_test(NAME deb_package_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deb_package_test.sh ${PROJECT_SOURCE_DIR})
# The longest of them (a minute and a half) starts early, beside the
# PostgreSQL suites' chain, instead of after everything (COST).
set_tests_properties(deb_package_test PROPERTIES SKIP_RETURN_CODE 77
  TIMEOUT 900 COST 500)
