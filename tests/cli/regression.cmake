# SPDX-License-Identifier: BSD-3-Clause
# The paper scenarios' metrics against the values recorded before the schema refactoring.
if(TARGET ehs)
  add_test(NAME cli_paper_regression
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/cli_regression_test.py $<TARGET_FILE:ehs> ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli_paper_regression PROPERTIES TIMEOUT 600)
endif()
