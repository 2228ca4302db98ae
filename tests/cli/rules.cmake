# SPDX-License-Identifier: BSD-3-Clause
# Every described rule broken once through `ehs run --set` (generated from `ehs keys --json`).
if(TARGET ehs)
  add_test(NAME cli_every_rule
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/cli_rules_test.py $<TARGET_FILE:ehs> ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli_every_rule PROPERTIES TIMEOUT 600)
endif()
