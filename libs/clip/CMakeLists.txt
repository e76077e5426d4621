cgpipe_add_module(clip DEPS cgpipe::core)

# Weiler-Atherton peers (tests and bench only): GEOS (geos_c) and Clipper 6 (polyclipping).
find_library(CGPIPE_GEOS_C geos_c)
find_library(CGPIPE_POLYCLIPPING polyclipping)
if(TARGET cgpipe_clip_tests)
  if(NOT CGPIPE_GEOS_C)
    message(FATAL_ERROR "libgeos-dev (geos_c) is needed by the clip tests")
  endif()
  target_link_libraries(cgpipe_clip_tests PRIVATE ${CGPIPE_GEOS_C})
endif()
if(TARGET bench_bench_polygon_clip AND CGPIPE_GEOS_C AND CGPIPE_POLYCLIPPING)
  target_link_libraries(bench_bench_polygon_clip PRIVATE ${CGPIPE_GEOS_C} ${CGPIPE_POLYCLIPPING})
endif()
