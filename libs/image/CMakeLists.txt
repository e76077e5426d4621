cgpipe_add_module(image DEPS cgpipe::core PRIVATE PkgConfig::DEFLATE)
