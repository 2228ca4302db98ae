# SPDX-License-Identifier: BSD-3-Clause
# examples/posix_1khz.c: a 1 kHz POSIX task around the C ABI (C99 + POSIX), built here and run for
# about one second (SCHED_FIFO where permitted; it passes at normal priority too).
if(TARGET ehs_rt AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_executable(posix_1khz ${CMAKE_SOURCE_DIR}/examples/posix_1khz.c)
  target_link_libraries(posix_1khz PRIVATE ehs_rt ehs_model m)
  set_target_properties(posix_1khz PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
    LINKER_LANGUAGE CXX RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  target_compile_options(posix_1khz PRIVATE -Wall -Wextra -pedantic -Werror)
  add_test(NAME example_posix_1khz COMMAND posix_1khz 1.0)
  # A 5 ms stall once at 0.3 s: the overrun is detected, the controller reports the late sample.
  add_test(NAME example_posix_1khz_overrun COMMAND posix_1khz 1.0 5)
  set_tests_properties(example_posix_1khz example_posix_1khz_overrun PROPERTIES TIMEOUT 60)
endif()
