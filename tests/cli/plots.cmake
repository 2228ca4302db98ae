# SPDX-License-Identifier: BSD-3-Clause
# Figures (python/ehs/plot): formats, one-/two-column sizes, fonts >= 8 pt, panels; on small runs of `ehs`.
if(TARGET ehs)
  add_test(NAME plots
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/test_plots.py $<TARGET_FILE:ehs> ${CMAKE_SOURCE_DIR})
  set_tests_properties(plots PROPERTIES TIMEOUT 600)
endif()
