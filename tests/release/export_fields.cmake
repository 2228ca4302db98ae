# SPDX-License-Identifier: BSD-3-Clause
# ehs export carries controller.input_gain_factor as its own field, and no absolute path
# (tests/release/export_fields_test.py).
if(TARGET ehs)
  add_test(NAME export_fields
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/export_fields_test.py $<TARGET_FILE:ehs> ${CMAKE_SOURCE_DIR})
endif()
