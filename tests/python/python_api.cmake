# SPDX-License-Identifier: BSD-3-Clause
# The package as Python users expect it (tests/python/test_python_api.py): __version__, data_path(),
# ehs.plot from a Result, __dir__, numpydoc docstrings with examples.
if(TARGET ehs_python AND TARGET ehs)
  add_test(NAME python_api
    COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python/test_python_api.py)
  set_tests_properties(python_api PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;EHS_CLI=$<TARGET_FILE:ehs>;EHS_SOURCE_DIR=${CMAKE_SOURCE_DIR};EHS_VERSION=${PROJECT_VERSION};MPLBACKEND=Agg")
endif()
# ehs.Controller with the whole C ABI input and output (tests/python/test_python_controller.py).
if(TARGET ehs_python)
  add_test(NAME python_controller
    COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python/test_python_controller.py)
  set_tests_properties(python_controller PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;EHS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endif()
