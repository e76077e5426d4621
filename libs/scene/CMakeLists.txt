cgpipe_add_module(scene DEPS cgpipe::geometry cgpipe::image)
