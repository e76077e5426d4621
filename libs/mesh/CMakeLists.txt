find_package(tinyobjloader REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
cgpipe_add_module(mesh DEPS cgpipe::core PRIVATE tinyobjloader::tinyobjloader nlohmann_json::nlohmann_json
  TEST_DEPS tinyobjloader::tinyobjloader)
