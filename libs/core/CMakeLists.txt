cgpipe_add_module(core DEPS glm::glm TBB::tbb fmt::fmt)
