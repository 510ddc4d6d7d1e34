# A project outside focustune that embeds it: configure with
#   cmake -S examples/localize -B build-example -DCMAKE_PREFIX_PATH=<focustune install prefix>
cmake_minimum_required(VERSION 3.20)
project(focustune_example C)
find_package(focustune 0.1 REQUIRED)
add_executable(localize_ppm localize_ppm.c)
target_link_libraries(localize_ppm PRIVATE focustune::focustune)
