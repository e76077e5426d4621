# Debian's libstb already holds the stb_image implementation (libstb.so exports stbi_load*),
# so it is linked rather than compiled here. GLOBAL: targets in other directories link it
# through cgpipe_image's link interface.
if(NOT TARGET PkgConfig::STB)
  pkg_check_modules(STB REQUIRED IMPORTED_TARGET GLOBAL stb)
endif()

cgpipe_add_module(image DEPS cgpipe::core PRIVATE PkgConfig::DEFLATE PkgConfig::STB
  TEST_DEPS PkgConfig::DEFLATE PkgConfig::STB)

# libpng is a peer, never a dependency: the tests decode our PNGs with it as a second,
# independent decoder, and the bench compares against it.
find_package(PNG QUIET)
if(TARGET cgpipe_image_tests AND PNG_FOUND)
  target_link_libraries(cgpipe_image_tests PRIVATE PNG::PNG)
  target_compile_definitions(cgpipe_image_tests PRIVATE CGPIPE_HAVE_LIBPNG=1)
endif()
if(TARGET bench_bench_png)
  if(NOT PNG_FOUND)
    message(FATAL_ERROR "bench_png compares with libpng: install libpng-dev")
  endif()
  target_link_libraries(bench_bench_png PRIVATE PNG::PNG PkgConfig::STB)
endif()
