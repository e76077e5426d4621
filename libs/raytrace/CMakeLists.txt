# raytrace links cgpipe::raster only for the lighting equation (raster/lighting.hpp), which
# every renderer shares; it should move down into scene, then this becomes cgpipe::scene alone.
cgpipe_add_module(raytrace DEPS cgpipe::scene cgpipe::raster)

# The bench compares with Embree 3 (Debian libembree-dev) when found; linked into it only.
if(TARGET bench_bench_raytrace)
  find_package(embree 3 QUIET)
  if(TARGET embree)
    target_link_libraries(bench_bench_raytrace PRIVATE embree)
    target_compile_definitions(bench_bench_raytrace PRIVATE CGPIPE_HAVE_EMBREE)
  endif()
endif()

# The Whitted hot path spans three files (traversal, primitive tests, shading): compiled as
# one translation unit so the primitive tests and the ray offset inline into their callers
# (~2.5% on the Whitted example; the other sources build as usual).
set_target_properties(cgpipe_raytrace PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
set_source_files_properties(src/intersect.cpp src/trace_scene.cpp src/whitted.cpp PROPERTIES UNITY_GROUP whitted_core)
