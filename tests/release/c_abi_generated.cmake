# SPDX-License-Identifier: BSD-3-Clause
# The committed C ABI files (include/ehs/rt/ehs_rt_params.h, src/rt/c_abi/c_abi_table.inc and
# c_abi_functions.inc, src/config/c_abi_config.inc, tools/c_abi_layout.txt) are what
# tools/gen_c_abi.cpp writes from the registry's rows and the descriptions now: fails when a row or
# a described field changed and they were not regenerated.
if(TARGET ehs_gen_c_abi)
  add_test(NAME c_abi_generated COMMAND ehs_gen_c_abi --check ${CMAKE_SOURCE_DIR})
endif()
