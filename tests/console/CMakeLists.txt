# The console in headless Chromium (Selenium), against objmem-server
# processes. Its screenshots go to the build folder; `cmake --build build
# --target console_figures` writes the README's (docs/figures/console*.png).
find_program(OBJMEM_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME console_browser_test
  COMMAND ${OBJMEM_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/console_test.py)
set_tests_properties(console_browser_test PROPERTIES
  SKIP_RETURN_CODE 77
  TIMEOUT 600
  ENVIRONMENT "OBJMEM_SERVER_BINARY=$<TARGET_FILE:objmem-server>;OBJMEM_CLI_BINARY=$<TARGET_FILE:objmem>;OBJMEM_TEST_DATA_DIR=${PROJECT_SOURCE_DIR}/tests/data;OBJMEM_CONSOLE_SCREENSHOT=${CMAKE_CURRENT_BINARY_DIR}/figures/console.png;OBJMEM_REAL_SCENE=${OBJMEM_SHARED_DIR}/datasets/scenes/table_scene_mug_stereo_textured.pcd;PYTHONDONTWRITEBYTECODE=1")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/figures)
add_custom_target(console_figures
  COMMAND ${CMAKE_COMMAND} -E env
    OBJMEM_SERVER_BINARY=$<TARGET_FILE:objmem-server>
    OBJMEM_CLI_BINARY=$<TARGET_FILE:objmem>
    OBJMEM_TEST_DATA_DIR=${PROJECT_SOURCE_DIR}/tests/data
    OBJMEM_CONSOLE_SCREENSHOT=${PROJECT_SOURCE_DIR}/docs/figures/console.png
    OBJMEM_REAL_SCENE=${OBJMEM_SHARED_DIR}/datasets/scenes/table_scene_mug_stereo_textured.pcd
    PYTHONDONTWRITEBYTECODE=1
    ${OBJMEM_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/console_test.py
  DEPENDS objmem-server objmem
  COMMENT "The console's screenshots for the README (docs/figures)"
  USES_TERMINAL)
