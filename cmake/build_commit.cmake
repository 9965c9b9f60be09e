# Writes OUTPUT (a header defining OBJMEM_COMMIT: `git describe --always
# --dirty` of SOURCE_DIR, or "unknown" outside a git checkout) when its
# content changes, so that a new commit recompiles one file and an
# unchanged one nothing. Run at every build by the objmem_build_commit
# target (recognition/CMakeLists.txt).
execute_process(
  COMMAND git -C "${SOURCE_DIR}" describe --always --dirty --abbrev=12
  OUTPUT_VARIABLE commit
  OUTPUT_STRIP_TRAILING_WHITESPACE
  ERROR_QUIET
  RESULT_VARIABLE status)
if(NOT status EQUAL 0 OR commit STREQUAL "")
  set(commit "unknown")
endif()
set(content "#define OBJMEM_COMMIT \"${commit}\"\n")
set(old "")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
endif()
if(NOT old STREQUAL content)
  file(WRITE "${OUTPUT}" "${content}")
endif()
