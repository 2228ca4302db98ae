# SPDX-License-Identifier: BSD-3-Clause
# Hostile inputs to the `ehs` command line (exit 2/3 within seconds, naming the key).
if(TARGET ehs)
  add_test(NAME cli_harden
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/cli_harden_test.py $<TARGET_FILE:ehs> ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli_harden PROPERTIES TIMEOUT 600)
endif()
