# The console in headless Chromium (Selenium), against objmem-server
# processes; it saves the README's screenshot.
find_program(OBJMEM_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME console_browser_test
  COMMAND ${OBJMEM_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/console_test.py)
set_tests_properties(console_browser_test PROPERTIES
  SKIP_RETURN_CODE 77
  TIMEOUT 600
  ENVIRONMENT "OBJMEM_SERVER_BINARY=$<TARGET_FILE:objmem-server>;OBJMEM_CLI_BINARY=$<TARGET_FILE:objmem>;OBJMEM_TEST_DATA_DIR=${PROJECT_SOURCE_DIR}/tests/data;OBJMEM_CONSOLE_SCREENSHOT=${PROJECT_SOURCE_DIR}/docs/figures/console.png;OBJMEM_REAL_SCENE=${OBJMEM_SHARED_DIR}/datasets/scenes/table_scene_mug_stereo_textured.pcd;PYTHONDONTWRITEBYTECODE=1")
