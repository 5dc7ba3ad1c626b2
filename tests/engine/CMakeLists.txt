# Engine tests: headless lavapipe with the Khronos validation layer required.
# Mirroring the engine's folders; shared helpers (test_scene.h, rt_scene.h) here.
rtmesh_test(engine_test
  gpu/context_test.cpp
  gpu/external_test.cpp
  gpu/leak_check_test.cpp
  render/render_test.cpp
  present/window_test.cpp
  rt/rt_mesh_instance_test.cpp
  rt/rt_lod_cache_test.cpp
  rt/rt_frame_test.cpp
  LIBS rtmesh::engine)
target_include_directories(engine_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Frames the tests write (PNG), inside the build folder.
# The embedding test uses the host setup of samples/embed (raw Vulkan).
target_include_directories(engine_test PRIVATE ${PROJECT_SOURCE_DIR}/samples/embed)
target_compile_definitions(engine_test PRIVATE RTMESH_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output"
  RTMESH_GOLDEN_DIR="${PROJECT_SOURCE_DIR}/tests/golden")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/output)
# LD_PRELOAD helper for the LeakSanitizer run of these tests (run.sh, ASan
# stage): keeps the Vulkan driver and layer mapped until exit, so LSan can
# name them (tests/engine/lsan.supp).
add_library(rtmesh_lsan_keep_vk_modules MODULE lsan_keep_vk_modules.c)
target_link_libraries(rtmesh_lsan_keep_vk_modules PRIVATE ${CMAKE_DL_LIBS})
# A preloaded helper must not itself pull in the sanitizer runtimes.
set_target_properties(rtmesh_lsan_keep_vk_modules PROPERTIES PREFIX "" OUTPUT_NAME lsan_keep_vk_modules)
target_compile_options(rtmesh_lsan_keep_vk_modules PRIVATE -fno-sanitize=all)
target_link_options(rtmesh_lsan_keep_vk_modules PRIVATE -fno-sanitize=all)
# samples/walkthrough headless smoke run (bake, frames with validation, one-line errors).
if(TARGET walkthrough AND TARGET rtmesh)
  add_test(NAME walkthrough_headless
    COMMAND ${PROJECT_SOURCE_DIR}/samples/walkthrough/smoke.sh $<TARGET_FILE:rtmesh> $<TARGET_FILE:walkthrough>
            ${PROJECT_SOURCE_DIR} ${RTMESH_DATA_DIR} ${CMAKE_CURRENT_BINARY_DIR}/walkthrough_smoke)
  set_tests_properties(walkthrough_headless PROPERTIES TIMEOUT 300)
  # The soak's CI version: 2k frames, a selection change every frame, memory growth <= 5 %.
  add_test(NAME walkthrough_soak
    COMMAND ${PROJECT_SOURCE_DIR}/samples/walkthrough/soak.sh $<TARGET_FILE:rtmesh> $<TARGET_FILE:walkthrough>
            ${PROJECT_SOURCE_DIR} ${RTMESH_DATA_DIR} ${CMAKE_CURRENT_BINARY_DIR}/walkthrough_soak)
  set_tests_properties(walkthrough_soak PROPERTIES TIMEOUT 600)
endif()
