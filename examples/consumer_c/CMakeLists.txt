# SPDX-License-Identifier: BSD-3-Clause
# A C-only project (no C++ compiler enabled) on the real-time core of an installed ehs:
#   cmake -S examples/consumer_c -B build-c -DCMAKE_PREFIX_PATH=<ehs install prefix>
# The static ehs::rt brings the C++ runtime it needs (libstdc++, libm) with it; ehs::rt_shared is
# libehs_rt.so, found at run time through the RUNPATH CMake gives the program (docs/packaging.md).
cmake_minimum_required(VERSION 3.25)
project(ehs_consumer_c LANGUAGES C)
find_package(ehs 0.1 REQUIRED COMPONENTS rt)
foreach(kind static shared)
  add_executable(c_client_${kind} ${CMAKE_CURRENT_SOURCE_DIR}/../c_client.c)
  set_target_properties(c_client_${kind} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_link_libraries(c_client_${kind} PRIVATE m)
endforeach()
target_link_libraries(c_client_static PRIVATE ehs::rt)
target_link_libraries(c_client_shared PRIVATE ehs::rt_shared)
