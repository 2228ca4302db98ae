# SPDX-License-Identifier: BSD-3-Clause
# Figures for a journal (tests/release/figures_journal_test.py): TrueType/Type 1 fonts only in every PDF
# (pdffonts), no titles by default with captions.md beside the figures, distinct line styles,
# units on every axis, Monte Carlo and sweep figures as PNG/PDF/SVG.
if(TARGET ehs)
  find_program(EHS_PDFFONTS pdffonts)
  if(EHS_PDFFONTS)
    add_test(NAME figures_journal
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/figures_journal_test.py $<TARGET_FILE:ehs> ${CMAKE_SOURCE_DIR})
    set_tests_properties(figures_journal PROPERTIES TIMEOUT 600)
  else()
    message(WARNING "pdffonts (Debian: poppler-utils, scripts/install-deps.sh) not found: test figures_journal not registered")
  endif()
endif()
