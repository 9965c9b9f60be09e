// The source whose target builds the tests' precompiled header in clang's
// sanitizer build (tests/CMakeLists.txt, objmem_test_headers); it holds
// nothing of its own.
