# Engine tests: headless lavapipe with the Khronos validation layer required.
rtmesh_test(engine_test
  context_test.cpp
  render_test.cpp
  external_test.cpp
  LIBS rtmesh::engine)
# Frames the tests write (PNG), inside the build folder.
target_compile_definitions(engine_test PRIVATE RTMESH_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/output)
