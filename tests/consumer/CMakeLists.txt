# A separate project that uses an installed cgpipe through find_package (run by scripts/test).
cmake_minimum_required(VERSION 3.22)
project(cgpipe_consumer LANGUAGES CXX)
find_package(cgpipe REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE cgpipe::cgpipe)
