# SPDX-License-Identifier: BSD-3-Clause
# The installed package works for downstream users (ruckig's CI does the same):
#   ehs_install          cmake --install <this build> --prefix <this build>/_install
#   ehs_install_consumer examples/consumer, built with find_package(ehs) against that prefix, and run
#   ehs_install_c_client examples/c_client.c compiled by the plain C compiler as C99 against the
#                        installed ehs_rt.h and static libraries (-lstdc++ -lm), and run
# The last two require the first (a ctest fixture), so `ctest -R consumer` does the right thing.
#
# Sanitizer builds (EHS_SANITIZE set): the installed static libraries are instrumented, so the same
# -fsanitize flags are passed to the consumer build and to the C compile/link; nothing is skipped.
#
# This file has two modes: include()d by tests/CMakeLists.txt it registers the tests; run with
# `cmake -P` (CMAKE_SCRIPT_MODE_FILE set) it is the driver of the C-client test.

if(CMAKE_SCRIPT_MODE_FILE)
  # Script mode: -DCC=... -DSRC=... -DPREFIX=... -DLIBDIR=... -DOUT=... [-DSAN=...]
  set(_flags -std=c99 -Wall -Wextra -Wpedantic -Werror)
  if(SAN)
    list(APPEND _flags -fsanitize=${SAN} -fno-omit-frame-pointer)
  endif()
  execute_process(
    COMMAND ${CC} ${_flags} -I${PREFIX}/include ${SRC} ${PREFIX}/${LIBDIR}/libehs_rt.a
            ${PREFIX}/${LIBDIR}/libehs_model.a -lstdc++ -lm -o ${OUT}
    RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "compiling ${SRC} with ${CC} failed (${_rc}):\n${_out}\n${_err}")
  endif()
  execute_process(COMMAND ${OUT} RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
  message(STATUS "${_out}")
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "${OUT} failed (${_rc}):\n${_out}\n${_err}")
  endif()
  return()
endif()

include(GNUInstallDirs)
set(EHS_TEST_PREFIX ${CMAKE_BINARY_DIR}/_install)

add_test(NAME ehs_install
  COMMAND ${CMAKE_COMMAND} --install ${CMAKE_BINARY_DIR} --prefix ${EHS_TEST_PREFIX} --config $<CONFIG>)
set_tests_properties(ehs_install PROPERTIES FIXTURES_SETUP ehs_installed TIMEOUT 300)

set(_consumer_options
  -DCMAKE_PREFIX_PATH=${EHS_TEST_PREFIX}
  -DCMAKE_BUILD_TYPE=$<CONFIG>
  -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
  -DCMAKE_C_COMPILER=${CMAKE_C_COMPILER})
if(EHS_SANITIZE)
  list(APPEND _consumer_options
    "-DCMAKE_CXX_FLAGS=-fsanitize=${EHS_SANITIZE} -fno-omit-frame-pointer"
    "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=${EHS_SANITIZE}")
endif()
add_test(NAME ehs_install_consumer
  COMMAND ${CMAKE_CTEST_COMMAND}
    --build-and-test ${CMAKE_SOURCE_DIR}/examples/consumer ${CMAKE_BINARY_DIR}/_consumer
    --build-generator ${CMAKE_GENERATOR}
    --build-noclean
    --build-options ${_consumer_options}
    --test-command ${CMAKE_BINARY_DIR}/_consumer/consumer)
set_tests_properties(ehs_install_consumer PROPERTIES
  FIXTURES_REQUIRED ehs_installed TIMEOUT 600 PASS_REGULAR_EXPRESSION "consumer ok")

add_test(NAME ehs_install_c_client
  COMMAND ${CMAKE_COMMAND}
    -DCC=${CMAKE_C_COMPILER}
    -DSRC=${CMAKE_SOURCE_DIR}/examples/c_client.c
    -DPREFIX=${EHS_TEST_PREFIX}
    -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
    -DOUT=${CMAKE_BINARY_DIR}/_c_client
    -DSAN=${EHS_SANITIZE}
    -P ${CMAKE_CURRENT_LIST_FILE})
set_tests_properties(ehs_install_c_client PROPERTIES FIXTURES_REQUIRED ehs_installed TIMEOUT 300)
