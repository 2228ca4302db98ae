# SPDX-License-Identifier: BSD-3-Clause
find_package(GTest REQUIRED)
# The tests mirror the libraries: tests/<library>/test_<header>.cpp tests include/ehs/<library>/<header>.hpp
# (tests/README.md); all go into one GoogleTest binary with the support library tests/support/, and
# ctest lists each test case. A test file directly in tests/ is compiled too.
file(GLOB EHS_TEST_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
list(APPEND EHS_TEST_SRC ${CMAKE_CURRENT_SOURCE_DIR}/support/limit_malloc.cpp)
if(NOT TARGET ehs_studies)
  # Without the apps (EHS_BUILD_APPS=OFF) there are no scenario, results and studies libraries: their tests go too.
  list(FILTER EHS_TEST_SRC EXCLUDE REGEX "/tests/(scenario|results|studies|config)/[^/]*\\.cpp$")
endif()
if(NOT TARGET ehs_identify)
  list(FILTER EHS_TEST_SRC EXCLUDE REGEX "/tests/identify/[^/]*\\.cpp$")
endif()
add_executable(ehs_tests ${EHS_TEST_SRC})
target_include_directories(ehs_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # "support/..."
target_link_libraries(ehs_tests PRIVATE ehs_analysis GTest::gtest_main GTest::gmock Eigen3::Eigen Boost::headers
  SUNDIALS::sunlinsoldense SUNDIALS::sunmatrixdense SUNDIALS::nvecserial)  # test_cvode_eigen_lu.cpp (src/sim's solver)
if(TARGET ehs_studies)
  target_link_libraries(ehs_tests PRIVATE ehs_studies)
  target_compile_definitions(ehs_tests PRIVATE EHS_HAVE_IO=1)
endif()
if(TARGET ehs_identify)
  target_link_libraries(ehs_tests PRIVATE ehs_identify)
endif()
target_compile_options(ehs_tests PRIVATE ${EHS_WARNINGS})
target_compile_definitions(ehs_tests PRIVATE EHS_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  EHS_BINARY_DIR="${CMAKE_BINARY_DIR}")
include(GoogleTest)
gtest_discover_tests(ehs_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Extra test drivers live in cmake files, one per topic, beside their tests: tests/cli/ (the
# command line end to end), tests/python/ (the one pytest tree: the Python package), tests/release/
# (docs, packaging, installs, the C ABI's generated files), so that independent work does not edit
# the same file.
# One pytest file of tests/python/ as a ctest test, against the build tree's package and CLI:
# ehs_pytest(NAME FILE TIMEOUT [ENV...]) (FILE relative to tests/python/; ENV: more variables).
function(ehs_pytest name file timeout)
  if(NOT (TARGET ehs_python AND TARGET ehs))
    return()
  endif()
  add_test(NAME ${name}
    COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python/${file})
  string(JOIN ";" _env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "EHS_CLI=$<TARGET_FILE:ehs>"
    "EHS_SOURCE_DIR=${CMAKE_SOURCE_DIR}" ${ARGN})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${timeout} ENVIRONMENT "${_env}")
endfunction()

file(GLOB EHS_TEST_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cmake)
foreach(f ${EHS_TEST_CMAKE})
  include(${f})
endforeach()
