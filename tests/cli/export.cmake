# SPDX-License-Identifier: BSD-3-Clause
# End-to-end tests of `ehs export` (tests/cli/cli_export_test.py): the C output compiled as C99 against
# ehs_rt.h and linked with the shared libraries libehs_config.so / libehs_rt.so.
if(TARGET ehs AND TARGET ehs_config_shared)
  add_test(NAME cli_export
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/cli_export_test.py $<TARGET_FILE:ehs> ${CMAKE_SOURCE_DIR}
      ${CMAKE_C_COMPILER} "${CMAKE_SOURCE_DIR}/include:${CMAKE_BINARY_DIR}/generated"
      $<TARGET_FILE_DIR:ehs_config_shared> "${EHS_SANITIZE}")
  set_tests_properties(cli_export PROPERTIES TIMEOUT 600)
endif()
