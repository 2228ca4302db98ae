# SPDX-License-Identifier: BSD-3-Clause
# A minimal project using the installed ehs package, as a downstream user would:
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<ehs install prefix>
cmake_minimum_required(VERSION 3.25)
project(ehs_consumer LANGUAGES C CXX)
find_package(ehs 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ehs::rt)
