# SPDX-License-Identifier: BSD-3-Clause
cmake_minimum_required(VERSION 3.25)
# The version lives here and only here; include/ehs/version.hpp is generated from it.
project(ehs VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(EHS_BUILD_TESTS "Build the test suite" ON)
option(EHS_BUILD_BENCHMARKS "Build the benchmarks" ON)
set(EHS_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
option(EHS_BUILD_APPS "Build the ehs command-line tool (needs toml++, CLI11, fmt)" ON)
# Shared libraries beside the static ones (docs/packaging.md): libehs_rt.so (real-time core + C
# ABI) and libehs_config.so, versioned from project(VERSION), SONAME lib*.so.<major>. The ehs tool
# and the tests link the static libraries.
option(EHS_BUILD_SHARED "Also build the shared libraries libehs_rt.so and libehs_config.so" ON)
# The Python module ehs._core (python/): on by default when pybind11 (Debian's pybind11-dev) is found.
# The interpreter is the system's (/usr/bin/python3, where Debian's numpy/pandas are), not a pyenv
# shim on PATH; pass -DPython_EXECUTABLE=... for another.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
# Not by default under sanitizers: /usr/bin/python3 cannot load an ASan-instrumented module.
set(_ehs_python_default OFF)
if(pybind11_FOUND AND NOT EHS_SANITIZE)
  set(_ehs_python_default ON)
endif()
option(EHS_BUILD_PYTHON "Build the Python module ehs._core (needs pybind11 and the apps' libraries)" ${_ehs_python_default})
option(EHS_BUILD_FUZZERS "Build the libFuzzer targets of fuzz/ (clang only; scripts/fuzz.sh)" OFF)

if(EHS_SANITIZE)
  add_compile_options(-fsanitize=${EHS_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${EHS_SANITIZE})
endif()

set(EHS_WARNINGS -Wall -Wextra -Wpedantic)
# Nothing in ehs reads errno after a math call; without this, std::sqrt cannot be inlined and
# sin/cos pairs cannot be fused. It does not relax IEEE semantics (unlike -ffast-math).
add_compile_options(-fno-math-errno)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
# CVODE (BDF) for the continuous loop's stiff-capable integrator (sim.integrator = "cvode_bdf").
find_package(SUNDIALS 6 REQUIRED COMPONENTS cvode nvecserial sunmatrixdense sunlinsoldense)

configure_file(cmake/version.hpp.in ${CMAKE_BINARY_DIR}/generated/ehs/version.hpp @ONLY)
# ehs.__version__ (python/ehs/__init__.py): beside the package in the build tree, installed with it.
configure_file(cmake/_version.py.in ${CMAKE_BINARY_DIR}/python/ehs/_version.py @ONLY)

# One library per layer; each looks only down. Sources are picked up per folder.
function(ehs_layer name)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${name}/*.cpp)
  add_library(ehs_${name} STATIC ${_src})
  add_library(ehs::${name} ALIAS ehs_${name})
  set_target_properties(ehs_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(ehs_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
    $<INSTALL_INTERFACE:include>)
  target_compile_options(ehs_${name} PRIVATE ${EHS_WARNINGS})
  target_compile_features(ehs_${name} PUBLIC cxx_std_20)
endfunction()

ehs_layer(model)
ehs_layer(rt)
# The C ABI's internals (src/rt/c_abi/: the C <-> C++ mapping of the params and input structs,
# the generated table), shared by the two C ABIs (rt's ehs_rt.h, config's ehs_config.h) and the
# generator tools/gen_c_abi. Headers only, internal: never installed, linked only in the build tree.
add_library(ehs_c_abi_internal INTERFACE)
target_include_directories(ehs_c_abi_internal INTERFACE ${CMAKE_SOURCE_DIR}/src/rt/c_abi)
# Eigen is header-only and used in the .cpp files only: not part of the installed rt target.
target_link_libraries(ehs_rt PUBLIC ehs_model PRIVATE $<BUILD_INTERFACE:Eigen3::Eigen>
  $<BUILD_INTERFACE:ehs_c_abi_internal>)
ehs_layer(sim)
target_link_libraries(ehs_sim PUBLIC ehs_rt PRIVATE Boost::headers Eigen3::Eigen
  SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)
ehs_layer(analysis)
target_link_libraries(ehs_analysis PUBLIC ehs_sim PRIVATE Boost::headers Eigen3::Eigen)
set(EHS_INSTALL_TARGETS ehs_sim ehs_analysis)
set(EHS_RT_INSTALL_TARGETS ehs_model ehs_rt)
set(EHS_CONFIG_INSTALL_TARGETS)

if(EHS_BUILD_APPS)
  find_package(fmt REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(tomlplusplus REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  # The configuration library: rt parameters from a TOML/JSON text (toml++ and the rt core only).
  ehs_layer(config)
  target_link_libraries(ehs_config PUBLIC ehs_rt PRIVATE tomlplusplus::tomlplusplus
    $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:ehs_c_abi_internal>)
  list(APPEND EHS_CONFIG_INSTALL_TARGETS ehs_config)
  # The toolkit above analysis, one library per job (docs/architecture.md):
  #   scenario  reading, validating and assembling a scenario file (toml++, the rules, the registry);
  #   results   what a run writes: trace, metrics, publication of an output directory;
  #   studies   run, compare, design checks, Monte Carlo, sweep, replay, effects, tune reports.
  # The TOML depth scanner is the configuration library's (ehs/config/toml_depth.hpp): one for both doors.
  ehs_layer(scenario)
  target_link_libraries(ehs_scenario PUBLIC ehs_analysis PRIVATE ehs_config tomlplusplus::tomlplusplus fmt::fmt
    nlohmann_json::nlohmann_json)
  ehs_layer(results)
  target_link_libraries(ehs_results PUBLIC ehs_scenario PRIVATE fmt::fmt nlohmann_json::nlohmann_json)
  ehs_layer(studies)
  target_link_libraries(ehs_studies PUBLIC ehs_results ehs_scenario PRIVATE ehs_config tomlplusplus::tomlplusplus
    fmt::fmt nlohmann_json::nlohmann_json)
  file(GLOB EHS_APP_SRC CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/ehs/*.cpp)
  add_executable(ehs ${EHS_APP_SRC})
  target_link_libraries(ehs PRIVATE ehs_studies ehs_config CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
  target_compile_options(ehs PRIVATE ${EHS_WARNINGS})
  target_compile_definitions(ehs PRIVATE EHS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  list(APPEND EHS_INSTALL_TARGETS ehs_scenario ehs_results ehs_studies)
  # Identification of an axis from its logs (ehs identify / ehs excite, docs/identification.md):
  # Ceres Solver (Debian libceres-dev), for this library only.
  find_package(Ceres REQUIRED)
  ehs_layer(identify)
  target_link_libraries(ehs_identify PUBLIC ehs_studies PRIVATE Ceres::ceres Eigen3::Eigen fmt::fmt tomlplusplus::tomlplusplus
    nlohmann_json::nlohmann_json)
  target_link_libraries(ehs PRIVATE ehs_identify)
  install(TARGETS ehs RUNTIME DESTINATION bin)
  install(DIRECTORY scripts/ DESTINATION share/ehs/scripts)
  install(DIRECTORY scenarios/ DESTINATION share/ehs/scenarios)
  include(cmake/ehsPython.cmake)  # the package ehs into the interpreter's package directory (EHS_PYTHON_INSTALL_DIR)
endif()

# Shared libraries, the installed package (components rt, config, full), pkg-config files.
include(cmake/ehsPackaging.cmake)

if(EHS_BUILD_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "EHS_BUILD_PYTHON=ON needs pybind11 (Debian: pybind11-dev python3-dev)")
  endif()
  if(NOT TARGET ehs_studies)
    message(FATAL_ERROR "EHS_BUILD_PYTHON=ON needs EHS_BUILD_APPS=ON (the module wraps the scenario, results and studies libraries)")
  endif()
  add_subdirectory(python)
endif()

add_subdirectory(tools)  # ehs_gen_c_abi: the C ABI's params structs from the descriptions
include(cmake/ehsDocs.cmake)  # the API reference (Doxygen), target ehs_api_docs

if(EHS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(EHS_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(EHS_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
