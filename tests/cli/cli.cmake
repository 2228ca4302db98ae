# SPDX-License-Identifier: BSD-3-Clause
# End-to-end tests of the `ehs` command line (exit codes, outputs, atomicity), in Python.
if(TARGET ehs)
  add_test(NAME cli_end_to_end
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/cli_test.py $<TARGET_FILE:ehs> ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli_end_to_end PROPERTIES TIMEOUT 900)
endif()
