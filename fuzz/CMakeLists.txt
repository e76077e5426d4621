# Every parser has a libFuzzer target fuzz/fuzz_<name>.cpp defining LLVMFuzzerTestOneInput.
# With CGPIPE_BUILD_FUZZ (clang) they link -fsanitize=fuzzer; otherwise they link a small
# replay main, and ctest runs each over its corpus fuzz/corpus/<name>/ (so the corpus is a
# regression suite in every build, the sanitizer build included).
file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${fuzz_srcs})
  get_filename_component(name ${src} NAME_WE)
  string(REPLACE "fuzz_" "" short ${name})
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE cgpipe::cgpipe cgpipe_warnings)
  if(CGPIPE_BUILD_FUZZ)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    target_sources(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
    if(CGPIPE_BUILD_TESTS)
      add_test(NAME fuzz.${short} COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${short})
    endif()
  endif()
endforeach()
