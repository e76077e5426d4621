cgpipe_add_module(geometry DEPS cgpipe::mesh)

# Peers of the decimation benchmark, linked into the bench only.
if(TARGET bench_bench_simplify)
  find_package(meshoptimizer QUIET)
  if(TARGET meshoptimizer::meshoptimizer)
    target_link_libraries(bench_bench_simplify PRIVATE meshoptimizer::meshoptimizer)
    target_compile_definitions(bench_bench_simplify PRIVATE CGPIPE_HAVE_MESHOPTIMIZER)
  endif()
  find_package(OpenMesh QUIET)
  if(TARGET OpenMeshTools)
    target_link_libraries(bench_bench_simplify PRIVATE OpenMeshTools OpenMeshCore)
    target_compile_definitions(bench_bench_simplify PRIVATE CGPIPE_HAVE_OPENMESH _USE_MATH_DEFINES)
  endif()
endif()

# OpenSubdiv (Debian libosd-dev), linked into the test binary only: the subdivision test
# compares vertex positions with its Far refinement when the library is present.
if(TARGET cgpipe_geometry_tests)
  find_library(CGPIPE_OSD_CPU osdCPU)
  find_path(CGPIPE_OSD_INCLUDE opensubdiv/far/topologyRefinerFactory.h)
  if(CGPIPE_OSD_CPU AND CGPIPE_OSD_INCLUDE)
    target_link_libraries(cgpipe_geometry_tests PRIVATE ${CGPIPE_OSD_CPU})
    target_include_directories(cgpipe_geometry_tests SYSTEM PRIVATE ${CGPIPE_OSD_INCLUDE})
    target_compile_definitions(cgpipe_geometry_tests PRIVATE CGPIPE_HAVE_OPENSUBDIV)
  endif()
endif()
