cgpipe_add_module(clip DEPS cgpipe::core)
