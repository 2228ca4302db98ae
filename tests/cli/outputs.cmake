# SPDX-License-Identifier: BSD-3-Clause
# End-to-end tests of what `ehs` writes (publication as a whole, kills and failures at every step,
# concurrent runs, --out and scenario FILE rules, trace.columns.json), in Python.
if(TARGET ehs)
  add_test(NAME cli_outputs
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/cli_outputs_test.py $<TARGET_FILE:ehs> ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli_outputs PROPERTIES TIMEOUT 900)
endif()
