# SPDX-License-Identifier: BSD-3-Clause
# Packaging (docs/packaging.md): the shared libraries, the installed CMake package with its
# components, and the pkg-config files. Included from the top-level CMakeLists.txt after the
# layer libraries are defined.
#
#   component  targets                                   needs at find_package() time
#   rt         ehs::model ehs::rt (static), ehs::rt_shared nothing (C/C++ runtime only)
#   config     ehs::config (static), ehs::config_shared   toml++ (the static library links it)
#   full       ehs::sim ehs::analysis (scenario results studies) Eigen, Boost, SUNDIALS (, fmt, toml++)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# One shared library from the objects of static layers (compiled once: CMAKE_POSITION_INDEPENDENT_CODE).
function(ehs_shared_library name export_name)
  set(_objs)
  foreach(layer ${ARGN})
    list(APPEND _objs $<TARGET_OBJECTS:${layer}>)
  endforeach()
  add_library(${name} SHARED ${_objs})
  add_library(ehs::${export_name} ALIAS ${name})
  set_target_properties(${name} PROPERTIES
    EXPORT_NAME ${export_name}
    LINKER_LANGUAGE CXX
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}
    # Installed beside each other: libehs_config.so finds libehs_rt.so in its own directory.
    INSTALL_RPATH "$ORIGIN"
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
  target_include_directories(${name} INTERFACE
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${name} INTERFACE cxx_std_20)
endfunction()

if(EHS_BUILD_SHARED)
  # libehs_rt.so: the real-time core (model + rt) with the C ABI of ehs_rt.h.
  ehs_shared_library(ehs_rt_shared rt_shared ehs_model ehs_rt)
  set_target_properties(ehs_rt_shared PROPERTIES OUTPUT_NAME ehs_rt)
  target_link_libraries(ehs_rt_shared PRIVATE m)
  list(APPEND EHS_RT_INSTALL_TARGETS ehs_rt_shared)
  if(TARGET ehs_config)
    # libehs_config.so: the configuration library and its C ABI (ehs_config.h), over libehs_rt.so.
    ehs_shared_library(ehs_config_shared config_shared ehs_config)
    set_target_properties(ehs_config_shared PROPERTIES OUTPUT_NAME ehs_config)
    target_link_libraries(ehs_config_shared PUBLIC ehs_rt_shared PRIVATE tomlplusplus::tomlplusplus)
    list(APPEND EHS_CONFIG_INSTALL_TARGETS ehs_config_shared)
  endif()
endif()

# The static real-time core is C++: a C program (a C-only CMake project, whose linker is the C
# compiler's) linking ehs::rt or ehs::model gets the C++ runtime and libm with it.
target_link_libraries(ehs_model INTERFACE $<$<LINK_LANGUAGE:C>:stdc++> $<$<LINK_LANGUAGE:C>:m>)
# Installed programs find the installed shared libraries without LD_LIBRARY_PATH (the tool links
# the static libraries today; the RUNPATH keeps it so if that changes).
if(TARGET ehs)
  set_target_properties(ehs PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
endif()
# The examples (C hosts, a 1 kHz POSIX task, CMake consumers, Python), for reading and building.
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ehs/examples
  PATTERN __pycache__ EXCLUDE PATTERN .ipynb_checkpoints EXCLUDE)

set(EHS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ehs)
install(TARGETS ${EHS_RT_INSTALL_TARGETS} EXPORT ehsRtTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT ehsRtTargets NAMESPACE ehs:: DESTINATION ${EHS_CMAKE_DIR})
set(EHS_HAVE_CONFIG OFF)
if(EHS_CONFIG_INSTALL_TARGETS)
  set(EHS_HAVE_CONFIG ON)
  install(TARGETS ${EHS_CONFIG_INSTALL_TARGETS} EXPORT ehsConfigTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT ehsConfigTargets NAMESPACE ehs:: DESTINATION ${EHS_CMAKE_DIR})
endif()
install(TARGETS ${EHS_INSTALL_TARGETS} EXPORT ehsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT ehsTargets NAMESPACE ehs:: DESTINATION ${EHS_CMAKE_DIR})

install(DIRECTORY include/ehs DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_BINARY_DIR}/generated/ehs/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ehs)
configure_package_config_file(cmake/ehsConfig.cmake.in ${CMAKE_BINARY_DIR}/ehsConfig.cmake
  INSTALL_DESTINATION ${EHS_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/ehsConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/ehsConfig.cmake ${CMAKE_BINARY_DIR}/ehsConfigVersion.cmake
  DESTINATION ${EHS_CMAKE_DIR})

# pkg-config: relocatable (prefix from the .pc file's own directory).
file(RELATIVE_PATH EHS_PC_PREFIX_FROM_PCDIR "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
set(EHS_PC_FILES ehs-rt)
if(EHS_HAVE_CONFIG)
  list(APPEND EHS_PC_FILES ehs-config)
endif()
if(TARGET ehs_studies)
  list(APPEND EHS_PC_FILES ehs)
endif()
foreach(pc ${EHS_PC_FILES})
  configure_file(cmake/${pc}.pc.in ${CMAKE_BINARY_DIR}/pkgconfig/${pc}.pc @ONLY)
  install(FILES ${CMAKE_BINARY_DIR}/pkgconfig/${pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()
