# SPDX-License-Identifier: BSD-3-Clause
# What another person needs to reuse and cite ehs (CONTRIBUTING.md):
#   release_files  LICENSE, the SPDX line of every source file (and the check that finds a
#                  missing one), CITATION.cff, CHANGELOG.md (tests/release/release_files_test.py)
#   version        one version in project(VERSION), ehs --version, ehs.__version__, the SONAMEs,
#                  the .pc files and the C ABI's ehs_rt_library_version() of a fresh install
#                  (tests/release/version_test.py, on the ehs_pkg_install prefix of tests/release/packaging.cmake)
add_test(NAME release_files
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/release_files_test.py ${CMAKE_SOURCE_DIR} ${PROJECT_VERSION})
if(TARGET ehs AND TARGET ehs_python AND TARGET ehs_config_shared)
  include(GNUInstallDirs)
  add_test(NAME version
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/version_test.py ${PROJECT_VERSION} $<TARGET_FILE:ehs>
      ${CMAKE_BINARY_DIR}/_pkg_prefix ${CMAKE_INSTALL_LIBDIR} ${CMAKE_C_COMPILER} ${CMAKE_SOURCE_DIR} "${EHS_SANITIZE}")
  set_tests_properties(version PROPERTIES FIXTURES_REQUIRED ehs_pkg_installed TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python")
endif()
