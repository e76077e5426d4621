# The OpenGL agreement test (README.md): built only when Mesa's OSMesa is installed
# (libosmesa6-dev on Debian); elsewhere skipped with a message.
find_library(OSMESA_LIBRARY NAMES OSMesa)
find_path(OSMESA_INCLUDE_DIR GL/osmesa.h)
if(NOT OSMESA_LIBRARY OR NOT OSMESA_INCLUDE_DIR)
  message(STATUS "OSMesa not found: the OpenGL agreement test (tests/osmesa) is not built")
  return()
endif()
message(STATUS "OSMesa found (${OSMESA_LIBRARY}): building the OpenGL agreement test")

add_executable(osmesa_agreement main.cpp gl_context.cpp compare.cpp fixed_function.cpp cube_maps.cpp shadow_maps.cpp)
target_include_directories(osmesa_agreement PRIVATE ${OSMESA_INCLUDE_DIR})
target_link_libraries(osmesa_agreement PRIVATE cgpipe::raster cgpipe::image fmt::fmt ${OSMESA_LIBRARY} cgpipe_warnings)
add_test(NAME osmesa_agreement COMMAND osmesa_agreement)
# The limits were measured on llvmpipe (README.md): ask for it by name. Mesa's own allocations
# are not cgpipe's to leak-check under ASan.
set_tests_properties(osmesa_agreement PROPERTIES LABELS osmesa
  ENVIRONMENT "CGPIPE_TEST_OUT=${CMAKE_BINARY_DIR}/test-out;GALLIUM_DRIVER=llvmpipe;ASAN_OPTIONS=detect_leaks=0")
