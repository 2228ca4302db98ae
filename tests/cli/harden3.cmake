# SPDX-License-Identifier: BSD-3-Clause
# Third hardening round of the command line: every output target checked before the work, no
# study exits 0 on a result without a completed run, no inf/nan token in any JSON written.
if(TARGET ehs)
  add_test(NAME cli_harden3
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/cli_harden3_test.py $<TARGET_FILE:ehs> ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli_harden3 PROPERTIES TIMEOUT 600)
endif()
