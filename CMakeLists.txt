cmake_minimum_required(VERSION 3.22)
project(cgpipe VERSION 0.1.0 LANGUAGES CXX)

option(CGPIPE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(CGPIPE_BUILD_BENCH "Build the benchmarks (peers found when installed)" OFF)
option(CGPIPE_BUILD_FUZZ "Build the libFuzzer targets (clang only)" OFF)
option(CGPIPE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

find_program(CGPIPE_CCACHE ccache)
if(CGPIPE_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CGPIPE_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(CgpipeModule)

find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)

# Warnings and sanitizers live on INTERFACE targets, never in global flags.
add_library(cgpipe_warnings INTERFACE)
target_compile_options(cgpipe_warnings INTERFACE -Wall -Wextra -Wpedantic
  -Wno-missing-field-initializers $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local>)
add_library(cgpipe_sanitize INTERFACE)
if(CGPIPE_SANITIZE)
  target_compile_options(cgpipe_sanitize INTERFACE -fsanitize=address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(cgpipe_sanitize INTERFACE -fsanitize=address,undefined)
endif()
if(CGPIPE_BUILD_FUZZ AND (CGPIPE_BUILD_TESTS OR CGPIPE_BUILD_BENCH))
  # Their executables would link the instrumented libraries without libFuzzer's runtime.
  message(FATAL_ERROR "CGPIPE_BUILD_FUZZ builds the libFuzzer targets alone: set CGPIPE_BUILD_TESTS=OFF "
                      "and CGPIPE_BUILD_BENCH=OFF (the fuzz preset does)")
endif()
if(CGPIPE_BUILD_FUZZ)
  # Installed, they would fail any consumer's link the same way (the first install rule).
  install(CODE "message(FATAL_ERROR \"a CGPIPE_BUILD_FUZZ build is not installable: its libraries are instrumented for libFuzzer\")")
  # The libraries the fuzz targets call need coverage and ASan too, or libFuzzer is blind.
  target_compile_options(cgpipe_sanitize INTERFACE
    $<BUILD_INTERFACE:-fsanitize=fuzzer-no-link,address,undefined> $<BUILD_INTERFACE:-fno-omit-frame-pointer>)
endif()
install(TARGETS cgpipe_warnings cgpipe_sanitize EXPORT cgpipeTargets)

if(CGPIPE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(CGPIPE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

set(CGPIPE_DATA_DIR ${PROJECT_SOURCE_DIR}/tests/data)
set(CGPIPE_GOLDEN_DIR ${PROJECT_SOURCE_DIR}/tests/golden)

set(CGPIPE_MODULES "" CACHE INTERNAL "")
set(CGPIPE_BENCHES "" CACHE INTERNAL "")
# Modules, each depending only on those above it (ARCHITECTURE.md).
add_subdirectory(libs/core)
add_subdirectory(libs/image)
add_subdirectory(libs/clip)
add_subdirectory(libs/raster2d)
add_subdirectory(libs/mesh)
add_subdirectory(libs/geometry)
add_subdirectory(libs/scene)
add_subdirectory(libs/raster)
add_subdirectory(libs/raytrace)

add_library(cgpipe INTERFACE)
add_library(cgpipe::cgpipe ALIAS cgpipe)
target_link_libraries(cgpipe INTERFACE ${CGPIPE_MODULES})
install(TARGETS cgpipe EXPORT cgpipeTargets)

# The fuzz build is the libFuzzer targets alone (the program would link the instrumented
# libraries without the fuzzer runtime that defines the coverage callbacks).
if(NOT CGPIPE_BUILD_FUZZ)
  add_subdirectory(apps/cgpipe)
endif()
add_subdirectory(fuzz)
if(CGPIPE_BUILD_TESTS)
  add_subdirectory(tests/osmesa)  # the OpenGL agreement test; skips itself without OSMesa
endif()

include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/cgpipeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/cgpipeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cgpipe)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cgpipeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(EXPORT cgpipeTargets NAMESPACE cgpipe:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cgpipe)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cgpipeConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/cgpipeConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cgpipe)
