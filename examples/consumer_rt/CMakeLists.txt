# SPDX-License-Identifier: BSD-3-Clause
# A PLC-side project that uses only the real-time core of an installed ehs:
#   cmake -S examples/consumer_rt -B build-rt -DCMAKE_PREFIX_PATH=<ehs install prefix>
# find_package(ehs COMPONENTS rt) looks for no other package (no Eigen, Boost, SUNDIALS, toml++):
# the rt component needs nothing but the C and C++ runtime (docs/packaging.md).
cmake_minimum_required(VERSION 3.25)
project(ehs_consumer_rt LANGUAGES C CXX)
find_package(ehs 0.1 REQUIRED COMPONENTS rt)
# C++ API, static library.
add_executable(consumer_rt_cpp main.cpp)
target_link_libraries(consumer_rt_cpp PRIVATE ehs::rt)
# C ABI, shared library libehs_rt.so.
add_executable(consumer_rt_c main.c)
set_target_properties(consumer_rt_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(consumer_rt_c PRIVATE ehs::rt_shared m)
