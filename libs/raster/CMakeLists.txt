cgpipe_add_module(raster DEPS cgpipe::scene cgpipe::clip)
