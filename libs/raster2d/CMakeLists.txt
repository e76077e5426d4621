cgpipe_add_module(raster2d DEPS cgpipe::image cgpipe::clip)
