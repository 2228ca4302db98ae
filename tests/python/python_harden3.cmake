# SPDX-License-Identifier: BSD-3-Clause
# The Python door's option rules and Ctrl-C during long calls (tests/python/test_harden3.py).
if(TARGET ehs_python AND TARGET ehs)
  add_test(NAME python_harden3
    COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python/test_harden3.py)
  set_tests_properties(python_harden3 PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;EHS_CLI=$<TARGET_FILE:ehs>;EHS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endif()
