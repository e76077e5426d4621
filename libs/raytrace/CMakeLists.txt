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
