cmake_minimum_required(VERSION 3.25)
project(rtmesh VERSION 0.1.0 LANGUAGES C CXX)

# Options are on when rtmesh is the top-level project, off when it is embedded.
option(RTMESH_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(RTMESH_BUILD_BENCHMARKS "Build the benchmarks (not run by ctest)" ${PROJECT_IS_TOP_LEVEL})
option(RTMESH_BUILD_SAMPLES "Build the rtmesh CLI and samples" ${PROJECT_IS_TOP_LEVEL})
option(RTMESH_SANITIZE "Sanitizers: address,undefined or thread (empty: none)" "")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Warnings live on an interface target so dependencies' headers are not affected.
add_library(rtmesh_warnings INTERFACE)
target_compile_options(rtmesh_warnings INTERFACE -Wall -Wextra -Wpedantic)

if(RTMESH_SANITIZE)
  add_compile_options(-fsanitize=${RTMESH_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${RTMESH_SANITIZE})
endif()

add_subdirectory(third_party)
add_subdirectory(rt_mesh)
add_subdirectory(shaders)
add_subdirectory(engine)
if(RTMESH_BUILD_SAMPLES)
  add_subdirectory(samples)
endif()
if(RTMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- install / export -------------------------------------------------------
# cmake --install puts headers, the static libraries, the SPIR-V shaders
# (share/rtmesh/shaders) and a package config in lib/cmake/rtmesh. The package
# has one component per part (core, weights, asset, runtime, bake, engine),
# each its own export set, so a host that only renders does
#   find_package(rtmesh COMPONENTS runtime engine)
# and finds neither CLP, Eigen nor OpenSubdiv (samples/embed, ctest
# install_and_embed). The targets' install() rules live beside them in
# rt_mesh/ and engine/.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# rtmesh_warnings is a PRIVATE dependency of every static library, so it is
# named in their link interface ($<LINK_ONLY:...>: no compile options leak).
install(TARGETS rtmesh_warnings EXPORT rtmesh-core)
set(RTMESH_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/rtmesh)
set(RTMESH_INSTALL_SHADERDIR ${CMAKE_INSTALL_DATADIR}/rtmesh/shaders)
# What the config must find again: GLFW only when the engine links it;
# OpenSubdiv is linked by absolute path (rt_mesh/CMakeLists.txt).
get_target_property(_rtmesh_engine_libs rtmesh_engine LINK_LIBRARIES)
if("glfw" IN_LIST _rtmesh_engine_libs)
  set(RTMESH_EXPORT_GLFW ON)
else()
  set(RTMESH_EXPORT_GLFW OFF)
endif()
if(RTMESH_OSD_LIB AND RTMESH_OSD_INCLUDE)
  set(RTMESH_EXPORT_OSD_LIB "${RTMESH_OSD_LIB}")
else()
  set(RTMESH_EXPORT_OSD_LIB "")
endif()
foreach(component core weights asset runtime bake engine)
  install(EXPORT rtmesh-${component} NAMESPACE rtmesh:: FILE rtmesh-${component}-targets.cmake
          DESTINATION ${RTMESH_INSTALL_CMAKEDIR})
endforeach()
configure_package_config_file(cmake/rtmeshConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/rtmeshConfig.cmake
  INSTALL_DESTINATION ${RTMESH_INSTALL_CMAKEDIR}
  PATH_VARS RTMESH_INSTALL_SHADERDIR CMAKE_INSTALL_INCLUDEDIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/rtmeshConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rtmeshConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/rtmeshConfigVersion.cmake
  DESTINATION ${RTMESH_INSTALL_CMAKEDIR})
