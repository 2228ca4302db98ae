# SPDX-License-Identifier: BSD-3-Clause
# The C ABI's params structs and mapping table from the descriptions (gen_c_abi.cpp), built from
# the rt headers alone: `ehs_gen_c_abi --write <source dir>` regenerates, ctest c_abi_generated checks.
add_executable(ehs_gen_c_abi gen_c_abi.cpp)
target_include_directories(ehs_gen_c_abi PRIVATE ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(ehs_gen_c_abi PRIVATE ehs_c_abi_internal)
target_compile_options(ehs_gen_c_abi PRIVATE ${EHS_WARNINGS})
target_compile_features(ehs_gen_c_abi PRIVATE cxx_std_20)
