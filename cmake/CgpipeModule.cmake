# cgpipe_add_module(NAME DEPS <public deps> [PRIVATE <private deps>])
# One static library per module (cgpipe::NAME), its GoogleTest binary from tests/*.cpp and
# its benchmarks from bench/*.cpp. The link graph is the layering of ARCHITECTURE.md.
function(cgpipe_add_module name)
  cmake_parse_arguments(M "" "" "DEPS;PRIVATE;TEST_DEPS" ${ARGN})
  set(dir ${CMAKE_CURRENT_SOURCE_DIR})
  file(GLOB srcs CONFIGURE_DEPENDS ${dir}/src/*.cpp)
  set(tgt cgpipe_${name})
  add_library(${tgt} STATIC ${srcs})
  add_library(cgpipe::${name} ALIAS ${tgt})
  target_include_directories(${tgt} PUBLIC
    $<BUILD_INTERFACE:${dir}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${tgt} PUBLIC ${M_DEPS} cgpipe_sanitize
    PRIVATE ${M_PRIVATE} $<BUILD_INTERFACE:cgpipe_warnings>)
  target_compile_features(${tgt} PUBLIC cxx_std_20)
  set_target_properties(${tgt} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  install(TARGETS ${tgt} EXPORT cgpipeTargets)
  install(DIRECTORY ${dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  set(CGPIPE_MODULES ${CGPIPE_MODULES} ${tgt} CACHE INTERNAL "")

  file(GLOB tests CONFIGURE_DEPENDS ${dir}/tests/*.cpp)
  if(CGPIPE_BUILD_TESTS AND tests)
    add_executable(${tgt}_tests ${tests})
    target_link_libraries(${tgt}_tests PRIVATE ${tgt} ${M_TEST_DEPS} cgpipe_warnings
      GTest::gtest GTest::gtest_main)
    target_include_directories(${tgt}_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
    target_compile_definitions(${tgt}_tests PRIVATE
      CGPIPE_DATA_DIR="${CGPIPE_DATA_DIR}" CGPIPE_GOLDEN_DIR="${CGPIPE_GOLDEN_DIR}")
    gtest_discover_tests(${tgt}_tests DISCOVERY_MODE PRE_TEST
      PROPERTIES ENVIRONMENT "CGPIPE_TEST_OUT=${CMAKE_BINARY_DIR}/test-out")
  endif()

  file(GLOB benches CONFIGURE_DEPENDS ${dir}/bench/*.cpp)
  if(CGPIPE_BUILD_BENCH AND benches)
    foreach(b ${benches})
      get_filename_component(bn ${b} NAME_WE)
      add_executable(bench_${bn} ${b})
      target_link_libraries(bench_${bn} PRIVATE ${tgt} benchmark::benchmark)
      target_compile_definitions(bench_${bn} PRIVATE CGPIPE_DATA_DIR="${CGPIPE_DATA_DIR}")
      set(CGPIPE_BENCHES ${CGPIPE_BENCHES} bench_${bn} CACHE INTERNAL "")
    endforeach()
  endif()
endfunction()
