# SPDX-License-Identifier: BSD-3-Clause
# ehs excite / identify / recovery end to end (tests/cli/cli_identify_test.py) and ehs.identify from
# Python against the CLI (tests/python/test_identify.py); docs/identification.md.
if(TARGET ehs AND TARGET ehs_identify)
  add_test(NAME cli_identify
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/cli_identify_test.py $<TARGET_FILE:ehs> ${CMAKE_SOURCE_DIR})
  # EHS_SANITIZE: the 20 s workflow is skipped in sanitizer builds (tests/cli/cli_identify_test.py).
  set_tests_properties(cli_identify PROPERTIES TIMEOUT 300 ENVIRONMENT "EHS_SANITIZE=${EHS_SANITIZE}")
endif()
if(TARGET ehs_identify)
  ehs_pytest(python_identify test_identify.py 300)
endif()
