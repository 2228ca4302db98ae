# SPDX-License-Identifier: BSD-3-Clause
# ehs replay: a controller run over a logged sequence (tests/cli/cli_replay_test.py).
if(TARGET ehs)
  add_test(NAME cli_replay
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/cli_replay_test.py $<TARGET_FILE:ehs> ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli_replay PROPERTIES TIMEOUT 300)
endif()
