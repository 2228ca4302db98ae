# SPDX-License-Identifier: BSD-3-Clause
# The API reference builds from the headers with no Doxygen warning (tests/release/api_reference_test.py).
if(DOXYGEN_EXECUTABLE)
  add_test(NAME api_reference
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/api_reference_test.py ${DOXYGEN_EXECUTABLE} ${EHS_DOXYFILE})
  set_tests_properties(api_reference PROPERTIES TIMEOUT 300)
else()
  message(WARNING "doxygen (Debian: doxygen, scripts/install-deps.sh) not found: test api_reference not registered")
endif()
