# SPDX-License-Identifier: BSD-3-Clause
# The Python module (python/ehs, ehs._core): pytest of tests/python/test_python.py against the CLI.
if(TARGET ehs_python AND TARGET ehs)
  add_test(NAME python
    COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python/test_python.py)
  set_tests_properties(python PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;EHS_CLI=$<TARGET_FILE:ehs>;EHS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endif()
# ehs.tune / check / montecarlo / sweep against the CLI's files, and Monte Carlo on a local Dask cluster.
if(TARGET ehs_python AND TARGET ehs)
  add_test(NAME python_design_tools
    COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python/test_design_tools.py)
  set_tests_properties(python_design_tools PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;EHS_CLI=$<TARGET_FILE:ehs>;EHS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endif()
# The two-chamber plant from Python (tests/python/test_two_chamber.py).
if(TARGET ehs_python AND TARGET ehs)
  add_test(NAME python_two_chamber
    COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python/test_two_chamber.py)
  set_tests_properties(python_two_chamber PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;EHS_CLI=$<TARGET_FILE:ehs>;EHS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endif()
# ehs.replay: the same files as `ehs replay` (tests/python/test_replay.py).
if(TARGET ehs_python AND TARGET ehs)
  add_test(NAME python_replay
    COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python/test_replay.py)
  set_tests_properties(python_replay PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;EHS_CLI=$<TARGET_FILE:ehs>;EHS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endif()
