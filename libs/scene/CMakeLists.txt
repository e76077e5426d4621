cgpipe_add_module(scene DEPS cgpipe::mesh cgpipe::image)
