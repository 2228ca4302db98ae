# SPDX-License-Identifier: BSD-3-Clause
# libFuzzer targets (clang only; option EHS_BUILD_FUZZERS, off by default). scripts/fuzz.sh
# configures build-fuzz/ with clang-14 and runs each target on its seed corpus in corpus/<target>/.
# Every ehs library is instrumented for coverage and built with AddressSanitizer and
# UndefinedBehaviorSanitizer; any report, crash, uncaught exception or failed check is a finding.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "EHS_BUILD_FUZZERS needs clang with libFuzzer, e.g. "
    "-DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14")
endif()
if(NOT TARGET ehs_studies)
  message(FATAL_ERROR "EHS_BUILD_FUZZERS needs the scenario, results and studies libraries (EHS_BUILD_APPS=ON)")
endif()

set(EHS_FUZZ_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
foreach(lib ehs_model ehs_rt ehs_sim ehs_analysis ehs_config ehs_scenario ehs_results ehs_studies)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${EHS_FUZZ_SANITIZE})
endforeach()

foreach(target fuzz_scenario fuzz_rt_samples fuzz_override fuzz_config)
  add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/${target}.cpp)
  target_link_libraries(${target} PRIVATE ehs_studies)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer ${EHS_FUZZ_SANITIZE} ${EHS_WARNINGS})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer ${EHS_FUZZ_SANITIZE})
  target_compile_definitions(${target} PRIVATE EHS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endforeach()
target_link_libraries(fuzz_config PRIVATE ehs_config)
target_link_libraries(fuzz_scenario PRIVATE tomlplusplus::tomlplusplus)  # the scanner against the parser
