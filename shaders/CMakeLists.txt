# GLSL -> SPIR-V with glslang at build time, into the build folder (never committed).
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
set(RTMESH_SHADER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/mesh.vert ${CMAKE_CURRENT_SOURCE_DIR}/mesh.frag)
set(RTMESH_SHADER_DIR ${CMAKE_BINARY_DIR}/shaders CACHE INTERNAL "")
set(spv_outputs)
foreach(src ${RTMESH_SHADER_SOURCES})
  get_filename_component(name ${src} NAME)
  set(out ${RTMESH_SHADER_DIR}/${name}.spv)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${RTMESH_SHADER_DIR}
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.1 -o ${out} ${src}
    DEPENDS ${src} COMMENT "glslang ${name}" VERBATIM)
  list(APPEND spv_outputs ${out})
endforeach()
add_custom_target(rtmesh_shaders ALL DEPENDS ${spv_outputs})
