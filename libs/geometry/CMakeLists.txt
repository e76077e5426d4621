cgpipe_add_module(geometry DEPS cgpipe::mesh)
