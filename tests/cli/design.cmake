# SPDX-License-Identifier: BSD-3-Clause
# End-to-end tests of the design tools (ehs check, montecarlo, tune, sweep), in Python.
if(TARGET ehs)
  add_test(NAME cli_design
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/cli_design_test.py $<TARGET_FILE:ehs> ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli_design PROPERTIES TIMEOUT 600)
endif()
