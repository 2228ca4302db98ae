# SPDX-License-Identifier: BSD-3-Clause
# Packaging tests (docs/packaging.md):
#   ehs_pkg_install      cmake --install into a fresh prefix (<build>/_pkg_prefix, removed first)
#   ehs_pkg_consumer_rt  examples/consumer_rt configured with find_package(ehs COMPONENTS rt) against
#                        it, with Eigen, Boost, SUNDIALS, toml++ and fmt made unfindable
#                        (CMAKE_DISABLE_FIND_PACKAGE_*), built and run; its CMakeCache.txt and its
#                        build files (build.ninja / link.txt / flags) must not name Boost,
#                        SUNDIALS or Eigen
#   ehs_pkg_pkgconfig_c  examples/c_client.c compiled as C99 with `pkg-config --cflags --libs ehs-rt`
#                        against the installed shared library; the installed .so's SONAME is
#                        libehs_rt.so.<major>, the program NEEDs exactly that, has the prefix's
#                        library directory as RUNPATH, resolves the library from the prefix and
#                        runs, all with LD_LIBRARY_PATH unset
#   ehs_pkg_consumer_c   examples/consumer_c, a C-only CMake project (no C++ compiler enabled):
#                        examples/c_client.c on the static ehs::rt (which brings the C++ runtime)
#                        and on ehs::rt_shared, built and run with LD_LIBRARY_PATH unset
#   ehs_pkg_tool         the installed bin/ehs runs with LD_LIBRARY_PATH unset; the installed
#                        libehs_config.so has RUNPATH $ORIGIN; the examples are under share/ehs/examples
#   ehs_pkg_pkgconfig_config  examples/consumer_config/main.c with `pkg-config --cflags --libs
#                        ehs-config` against libehs_config.so: a controller from a scenario file,
#                        and a refused setting's message (LD_LIBRARY_PATH unset)
#   ehs_pkg_pkgconfig_full    examples/consumer_full/main.cpp with `pkg-config --cflags --libs ehs`
#                        (the whole toolkit): a scenario loaded and its controller built
# Sanitizer builds: the consumer and the C program get the same -fsanitize flags.
# Two modes, as tests/release/install_consumer.cmake: include()d it registers the tests; with `cmake -P`
# (CMAKE_SCRIPT_MODE_FILE) it runs the step STEP.

if(CMAKE_SCRIPT_MODE_FILE)
  cmake_policy(VERSION 3.25)  # if(... IN_LIST ...) in script mode
  function(run_checked)
    execute_process(COMMAND ${ARGN} RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
    if(NOT _rc EQUAL 0)
      string(REPLACE ";" " " _cmd "${ARGN}")
      message(FATAL_ERROR "failed (${_rc}): ${_cmd}\n${_out}\n${_err}")
    endif()
    set(_last_out "${_out}" PARENT_SCOPE)
  endfunction()
  # What the tests show runs without it (docs/packaging.md, "Running without LD_LIBRARY_PATH").
  unset(ENV{LD_LIBRARY_PATH})
  # The RUNPATH entries of an ELF file, each as a real path ($ORIGIN kept as it is).
  function(runpath_of file out)
    run_checked(objdump -p ${file})
    if(NOT _last_out MATCHES "RUNPATH +([^\n]+)\n")
      message(FATAL_ERROR "${file} has no RUNPATH:\n${_last_out}")
    endif()
    string(REPLACE ":" ";" _entries "${CMAKE_MATCH_1}")
    set(_real)
    foreach(e ${_entries})
      if(e MATCHES "^\\$ORIGIN")
        list(APPEND _real "${e}")
      else()
        file(REAL_PATH "${e}" _r)
        list(APPEND _real "${_r}")
      endif()
    endforeach()
    set(${out} "${_real}" PARENT_SCOPE)
  endfunction()

  if(STEP STREQUAL "install")
    file(REMOVE_RECURSE ${PREFIX})
    run_checked(${CMAKE_COMMAND} --install ${BUILD} --prefix ${PREFIX} --config ${CONFIG})
    foreach(f ${LIBDIR}/libehs_rt.so.${SOVERSION} ${LIBDIR}/libehs_rt.a ${LIBDIR}/pkgconfig/ehs-rt.pc
              share/ehs/examples/c_client.c share/ehs/examples/posix_1khz.c share/ehs/examples/consumer_c/CMakeLists.txt
              ${LIBDIR}/cmake/ehs/ehsConfig.cmake ${LIBDIR}/cmake/ehs/ehsRtTargets.cmake include/ehs/rt/ehs_rt.h)
      if(NOT EXISTS ${PREFIX}/${f})
        message(FATAL_ERROR "not installed: ${PREFIX}/${f}")
      endif()
    endforeach()
    message(STATUS "installed into ${PREFIX}")

  elseif(STEP STREQUAL "consumer_rt")
    file(REMOVE_RECURSE ${BIN})
    set(_opts -DCMAKE_PREFIX_PATH=${PREFIX} -DCMAKE_BUILD_TYPE=${CONFIG} -DCMAKE_CXX_COMPILER=${CXX}
              -DCMAKE_C_COMPILER=${CC})
    foreach(p Eigen3 Boost SUNDIALS tomlplusplus fmt)
      list(APPEND _opts -DCMAKE_DISABLE_FIND_PACKAGE_${p}=ON)
    endforeach()
    if(SAN)
      list(APPEND _opts "-DCMAKE_CXX_FLAGS=-fsanitize=${SAN} -fno-omit-frame-pointer"
                        "-DCMAKE_C_FLAGS=-fsanitize=${SAN} -fno-omit-frame-pointer"
                        "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=${SAN}")
    endif()
    run_checked(${CMAKE_COMMAND} -S ${SRC} -B ${BIN} -G ${GENERATOR} ${_opts})
    run_checked(${CMAKE_COMMAND} --build ${BIN})
    foreach(exe consumer_rt_cpp consumer_rt_c)
      run_checked(${BIN}/${exe})
      message(STATUS "${_last_out}")
      if(NOT _last_out MATCHES "${exe} ok")
        message(FATAL_ERROR "${exe} did not report ok:\n${_last_out}")
      endif()
    endforeach()
    # What the consumer's build saw: its cache (without the lines that disabled the packages) and
    # every file with compile or link lines.
    file(GLOB_RECURSE _files ${BIN}/build.ninja ${BIN}/*link.txt ${BIN}/*flags.make ${BIN}/*build.make)
    list(APPEND _files ${BIN}/CMakeCache.txt)
    set(_n 0)
    foreach(f ${_files})
      file(STRINGS ${f} _lines)
      foreach(line IN LISTS _lines)
        if(line MATCHES "^CMAKE_DISABLE_FIND_PACKAGE_" OR line MATCHES "^//")
          continue()
        endif()
        string(TOLOWER "${line}" _l)
        if(_l MATCHES "boost|sundials|eigen")
          message(FATAL_ERROR "${f} names ${CMAKE_MATCH_0}:\n${line}")
        endif()
      endforeach()
      math(EXPR _n "${_n} + 1")
    endforeach()
    if(_n LESS 2)
      message(FATAL_ERROR "found only ${_n} build files to check in ${BIN}")
    endif()
    message(STATUS "consumer_rt: ${_n} build files, none names Boost, SUNDIALS or Eigen")

  elseif(STEP STREQUAL "pkgconfig_c")
    set(ENV{PKG_CONFIG_PATH} ${PREFIX}/${LIBDIR}/pkgconfig)
    run_checked(pkg-config --cflags --libs ehs-rt)
    string(STRIP "${_last_out}" _pc)
    separate_arguments(_pc UNIX_COMMAND "${_pc}")
    if(NOT "${_pc}" MATCHES "-lehs_rt")
      message(FATAL_ERROR "pkg-config ehs-rt gives no -lehs_rt: ${_pc}")
    endif()
    set(_flags -std=c99 -Wall -Wextra -Wpedantic -Werror)
    if(SAN)
      list(APPEND _flags -fsanitize=${SAN} -fno-omit-frame-pointer)
    endif()
    run_checked(${CC} ${_flags} ${SRC} ${_pc} -lm -o ${OUT})
    # The installed library's SONAME, and the program's dependency on exactly it.
    set(_so ${PREFIX}/${LIBDIR}/libehs_rt.so.${SOVERSION})
    run_checked(objdump -p ${_so})
    if(NOT _last_out MATCHES "SONAME +libehs_rt\\.so\\.${SOVERSION}\n")
      message(FATAL_ERROR "${_so}: SONAME is not libehs_rt.so.${SOVERSION}:\n${_last_out}")
    endif()
    run_checked(objdump -p ${OUT})
    if(NOT _last_out MATCHES "NEEDED +libehs_rt\\.so\\.${SOVERSION}\n")
      message(FATAL_ERROR "${OUT} does not need libehs_rt.so.${SOVERSION}:\n${_last_out}")
    endif()
    if(_last_out MATCHES "libehs_model|libehs_rt\\.a")
      message(FATAL_ERROR "${OUT} links more than the shared library:\n${_last_out}")
    endif()
    runpath_of(${OUT} _rp)
    file(REAL_PATH ${PREFIX}/${LIBDIR} _libdir)
    if(NOT _libdir IN_LIST _rp)
      message(FATAL_ERROR "${OUT}: RUNPATH '${_rp}' does not name ${_libdir} (-Wl,-rpath of ehs-rt.pc)")
    endif()
    run_checked(ldd ${OUT})
    string(REGEX MATCH "libehs_rt\\.so\\.${SOVERSION} => [^ ]+" _resolved "${_last_out}")
    string(REGEX REPLACE "^.*=> " "" _resolved_path "${_resolved}")
    if(_resolved_path STREQUAL "" OR NOT EXISTS "${_resolved_path}")
      message(FATAL_ERROR "${OUT} does not find libehs_rt.so.${SOVERSION}: '${_resolved}'")
    endif()
    file(REAL_PATH "${_resolved_path}" _resolved_real)
    if(NOT _resolved_real MATCHES "^${_libdir}/")
      message(FATAL_ERROR "${OUT} resolves libehs_rt.so.${SOVERSION} elsewhere: '${_resolved}'")
    endif()
    run_checked(${OUT})
    message(STATUS "${_resolved}\n${_last_out}")
  elseif(STEP STREQUAL "pkgconfig_config")
    set(ENV{PKG_CONFIG_PATH} ${PREFIX}/${LIBDIR}/pkgconfig)
    run_checked(pkg-config --cflags --libs ehs-config)
    string(STRIP "${_last_out}" _pc)
    separate_arguments(_pc UNIX_COMMAND "${_pc}")
    set(_flags -std=c99 -Wall -Wextra -Wpedantic -Werror)
    if(SAN)
      list(APPEND _flags -fsanitize=${SAN} -fno-omit-frame-pointer)
    endif()
    run_checked(${CC} ${_flags} ${SRC} ${_pc} -lm -o ${OUT})
    run_checked(objdump -p ${OUT})
    if(NOT _last_out MATCHES "NEEDED +libehs_config\\.so\\.${SOVERSION}\n")
      message(FATAL_ERROR "${OUT} does not need libehs_config.so.${SOVERSION}:\n${_last_out}")
    endif()
    run_checked(${OUT} ${SCENARIO})
    message(STATUS "${_last_out}")
    if(NOT _last_out MATCHES "refused: plant.m: must be finite and > 0 \\(got -1\\)")
      message(FATAL_ERROR "unexpected output of ${OUT}:\n${_last_out}")
    endif()
  elseif(STEP STREQUAL "pkgconfig_full")
    set(ENV{PKG_CONFIG_PATH} ${PREFIX}/${LIBDIR}/pkgconfig)
    run_checked(pkg-config --cflags --libs ehs)
    string(STRIP "${_last_out}" _pc)
    separate_arguments(_pc UNIX_COMMAND "${_pc}")
    set(_flags -std=c++20)
    if(SAN)
      list(APPEND _flags -fsanitize=${SAN} -fno-omit-frame-pointer)
    endif()
    run_checked(${CXX} ${_flags} ${SRC} ${_pc} -o ${OUT})
    run_checked(${OUT} ${SCENARIO})
    message(STATUS "${_last_out}")
    if(NOT _last_out MATCHES "consumer_full ok")
      message(FATAL_ERROR "unexpected output of ${OUT}:\n${_last_out}")
    endif()
  elseif(STEP STREQUAL "consumer_c")
    file(REMOVE_RECURSE ${BIN})
    set(_opts -DCMAKE_PREFIX_PATH=${PREFIX} -DCMAKE_BUILD_TYPE=${CONFIG} -DCMAKE_C_COMPILER=${CC})
    if(SAN)
      list(APPEND _opts "-DCMAKE_C_FLAGS=-fsanitize=${SAN} -fno-omit-frame-pointer"
                        "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=${SAN}")
    endif()
    run_checked(${CMAKE_COMMAND} -S ${SRC} -B ${BIN} -G ${GENERATOR} ${_opts})
    file(STRINGS ${BIN}/CMakeCache.txt _cxx REGEX "^CMAKE_CXX_COMPILER:")
    if(_cxx)
      message(FATAL_ERROR "examples/consumer_c enabled C++: ${_cxx}")
    endif()
    run_checked(${CMAKE_COMMAND} --build ${BIN})
    foreach(kind static shared)
      set(_exe ${BIN}/c_client_${kind})
      run_checked(objdump -p ${_exe})
      if(kind STREQUAL "shared" AND NOT _last_out MATCHES "NEEDED +libehs_rt\\.so\\.${SOVERSION}\n")
        message(FATAL_ERROR "${_exe} does not need libehs_rt.so.${SOVERSION}:\n${_last_out}")
      endif()
      if(kind STREQUAL "static" AND _last_out MATCHES "NEEDED +libehs_rt")
        message(FATAL_ERROR "${_exe} needs the shared library:\n${_last_out}")
      endif()
      run_checked(${_exe})
      if(NOT _last_out MATCHES "\nok\n$")
        message(FATAL_ERROR "${_exe} did not report ok:\n${_last_out}")
      endif()
      message(STATUS "c_client_${kind} ok")
    endforeach()
  elseif(STEP STREQUAL "tool")
    run_checked(${PREFIX}/bin/ehs --version)
    string(STRIP "${_last_out}" _v)
    if(NOT _v STREQUAL VERSION)
      message(FATAL_ERROR "installed ehs --version says '${_v}', not ${VERSION}")
    endif()
    runpath_of(${PREFIX}/bin/ehs _rp)
    if(NOT "$ORIGIN/../${LIBDIR}" IN_LIST _rp)
      message(FATAL_ERROR "bin/ehs: RUNPATH '${_rp}' lacks $ORIGIN/../${LIBDIR}")
    endif()
    if(EXISTS ${PREFIX}/${LIBDIR}/libehs_config.so.${SOVERSION})
      set(_so ${PREFIX}/${LIBDIR}/libehs_config.so.${SOVERSION})
      runpath_of(${_so} _rp)
      if(NOT "$ORIGIN" IN_LIST _rp)
        message(FATAL_ERROR "${_so}: RUNPATH '${_rp}' is not $ORIGIN")
      endif()
      run_checked(ldd ${_so})
      if(NOT _last_out MATCHES "libehs_rt\\.so\\.${SOVERSION} => ${PREFIX}/${LIBDIR}/")
        message(FATAL_ERROR "${_so} does not find libehs_rt.so.${SOVERSION} beside it:\n${_last_out}")
      endif()
    endif()
    message(STATUS "installed ehs ${_v} runs; RUNPATHs set")
  else()
    message(FATAL_ERROR "tests/release/packaging.cmake: unknown STEP '${STEP}'")
  endif()
  return()
endif()

# The configuration library's unit tests (test_config.cpp) need it in the test binary.
if(TARGET ehs_config)
  target_link_libraries(ehs_tests PRIVATE ehs_config)
endif()

if(NOT EHS_BUILD_SHARED)
  return()
endif()
include(GNUInstallDirs)
set(_pkg_prefix ${CMAKE_BINARY_DIR}/_pkg_prefix)
set(_pkg_common -DPREFIX=${_pkg_prefix} -DLIBDIR=${CMAKE_INSTALL_LIBDIR} -DSOVERSION=${PROJECT_VERSION_MAJOR}
                -DCONFIG=$<CONFIG> -DSAN=${EHS_SANITIZE})
add_test(NAME ehs_pkg_install
  COMMAND ${CMAKE_COMMAND} -DSTEP=install -DBUILD=${CMAKE_BINARY_DIR} ${_pkg_common} -P ${CMAKE_CURRENT_LIST_FILE})
set_tests_properties(ehs_pkg_install PROPERTIES FIXTURES_SETUP ehs_pkg_installed TIMEOUT 300)
add_test(NAME ehs_pkg_consumer_rt
  COMMAND ${CMAKE_COMMAND} -DSTEP=consumer_rt ${_pkg_common}
    -DSRC=${CMAKE_SOURCE_DIR}/examples/consumer_rt -DBIN=${CMAKE_BINARY_DIR}/_pkg_consumer_rt
    -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER} -DCC=${CMAKE_C_COMPILER}
    -P ${CMAKE_CURRENT_LIST_FILE})
set_tests_properties(ehs_pkg_consumer_rt PROPERTIES FIXTURES_REQUIRED ehs_pkg_installed TIMEOUT 600)
add_test(NAME ehs_pkg_pkgconfig_c
  COMMAND ${CMAKE_COMMAND} -DSTEP=pkgconfig_c ${_pkg_common}
    -DCC=${CMAKE_C_COMPILER} -DSRC=${CMAKE_SOURCE_DIR}/examples/c_client.c -DOUT=${CMAKE_BINARY_DIR}/_pkg_c_client
    -P ${CMAKE_CURRENT_LIST_FILE})
set_tests_properties(ehs_pkg_pkgconfig_c PROPERTIES FIXTURES_REQUIRED ehs_pkg_installed TIMEOUT 300)
add_test(NAME ehs_pkg_consumer_c
  COMMAND ${CMAKE_COMMAND} -DSTEP=consumer_c ${_pkg_common}
    -DSRC=${CMAKE_SOURCE_DIR}/examples/consumer_c -DBIN=${CMAKE_BINARY_DIR}/_pkg_consumer_c
    -DGENERATOR=${CMAKE_GENERATOR} -DCC=${CMAKE_C_COMPILER}
    -P ${CMAKE_CURRENT_LIST_FILE})
set_tests_properties(ehs_pkg_consumer_c PROPERTIES FIXTURES_REQUIRED ehs_pkg_installed TIMEOUT 600)
if(TARGET ehs)
  add_test(NAME ehs_pkg_tool
    COMMAND ${CMAKE_COMMAND} -DSTEP=tool ${_pkg_common} -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_LIST_FILE})
  set_tests_properties(ehs_pkg_tool PROPERTIES FIXTURES_REQUIRED ehs_pkg_installed TIMEOUT 120)
endif()
if(TARGET ehs_config_shared)
  add_test(NAME ehs_pkg_pkgconfig_config
    COMMAND ${CMAKE_COMMAND} -DSTEP=pkgconfig_config ${_pkg_common}
      -DCC=${CMAKE_C_COMPILER} -DSRC=${CMAKE_SOURCE_DIR}/examples/consumer_config/main.c
      -DOUT=${CMAKE_BINARY_DIR}/_pkg_consumer_config
      -DSCENARIO=${CMAKE_SOURCE_DIR}/scenarios/paper/experiment_1khz.toml
      -P ${CMAKE_CURRENT_LIST_FILE})
  set_tests_properties(ehs_pkg_pkgconfig_config PROPERTIES FIXTURES_REQUIRED ehs_pkg_installed TIMEOUT 300)
endif()
if(TARGET ehs_studies)
  add_test(NAME ehs_pkg_pkgconfig_full
    COMMAND ${CMAKE_COMMAND} -DSTEP=pkgconfig_full ${_pkg_common}
      -DCXX=${CMAKE_CXX_COMPILER} -DSRC=${CMAKE_SOURCE_DIR}/examples/consumer_full/main.cpp
      -DOUT=${CMAKE_BINARY_DIR}/_pkg_consumer_full
      -DSCENARIO=${CMAKE_SOURCE_DIR}/scenarios/paper/experiment_1khz.toml
      -P ${CMAKE_CURRENT_LIST_FILE})
  set_tests_properties(ehs_pkg_pkgconfig_full PROPERTIES FIXTURES_REQUIRED ehs_pkg_installed TIMEOUT 600)
endif()
