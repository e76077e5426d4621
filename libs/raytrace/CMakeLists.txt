# raytrace links cgpipe::raster only for the lighting equation (raster/lighting.hpp), which
# every renderer shares; it should move down into scene, then this becomes cgpipe::scene alone.
cgpipe_add_module(raytrace DEPS cgpipe::scene cgpipe::raster)
