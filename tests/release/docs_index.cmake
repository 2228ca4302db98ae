# SPDX-License-Identifier: BSD-3-Clause
# docs/README.md links every doc; the README's and the index's links resolve (tests/release/docs_index_test.py).
add_test(NAME docs_index COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/docs_index_test.py ${CMAKE_SOURCE_DIR})
# The numbers docs/design-tools.md quotes from ehs tune / ehs check are their output now.
if(TARGET ehs)
  add_test(NAME docs_numbers
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/docs_numbers_test.py $<TARGET_FILE:ehs> ${CMAKE_SOURCE_DIR})
endif()
