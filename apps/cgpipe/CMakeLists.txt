file(GLOB cgpipe_app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(cgpipe_app ${cgpipe_app_srcs})
set_target_properties(cgpipe_app PROPERTIES OUTPUT_NAME cgpipe
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(cgpipe_app PRIVATE cgpipe::cgpipe CLI11::CLI11 cgpipe_warnings)
install(TARGETS cgpipe_app)

if(CGPIPE_BUILD_TESTS)
  # End-to-end tests of the CLI: each tests/cli/*.sh case runs the built program.
  file(GLOB cli_cases CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/cli/*.sh)
  foreach(case ${cli_cases})
    get_filename_component(name ${case} NAME_WE)
    add_test(NAME cli.${name} COMMAND bash ${case} $<TARGET_FILE:cgpipe_app>
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(cli.${name} PROPERTIES
      ENVIRONMENT "CGPIPE_DATA_DIR=${CGPIPE_DATA_DIR};CGPIPE_TEST_OUT=${CMAKE_BINARY_DIR}/test-out")
  endforeach()
endif()
