# SPDX-License-Identifier: BSD-3-Clause
# The API reference from the headers (docs/Doxyfile.in; Debian: doxygen, scripts/install-deps.sh):
#   cmake --build build --target ehs_api_docs   ->  build/docs/api/html/index.html
# Warnings are errors; ctest api_reference (tests/release/api_reference.cmake) builds it in every test run.
find_package(Doxygen QUIET)
if(DOXYGEN_EXECUTABLE)
  set(EHS_API_DOCS_DIR ${CMAKE_BINARY_DIR}/docs/api)
  set(EHS_DOXYFILE ${CMAKE_BINARY_DIR}/docs/Doxyfile)
  configure_file(${CMAKE_SOURCE_DIR}/docs/Doxyfile.in ${EHS_DOXYFILE} @ONLY)
  add_custom_target(ehs_api_docs COMMAND ${DOXYGEN_EXECUTABLE} ${EHS_DOXYFILE}
    COMMENT "API reference -> ${EHS_API_DOCS_DIR}/html/index.html" VERBATIM)
else()
  message(STATUS "doxygen not found: no API reference target (Debian: doxygen)")
endif()
