# SPDX-License-Identifier: BSD-3-Clause
# ehs effects: the controllers on the two-chamber plant with each effect of a real axis
# (tests/cli/cli_effects_test.py).
if(TARGET ehs)
  add_test(NAME cli_effects
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/cli_effects_test.py $<TARGET_FILE:ehs> ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli_effects PROPERTIES TIMEOUT 600)
endif()
