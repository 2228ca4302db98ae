# SPDX-License-Identifier: BSD-3-Clause
# ehs._core, the compiled part of the Python package python/ehs. In the build tree the package is
# ${CMAKE_BINARY_DIR}/python/ehs: links to the pure-Python files of python/ehs plus the module, so
# PYTHONPATH=${CMAKE_BINARY_DIR}/python /usr/bin/python3 -c "import ehs" works without installing.
set(EHS_PY_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/ehs)
file(MAKE_DIRECTORY ${EHS_PY_PACKAGE_DIR})
file(GLOB _ehs_py_entries CONFIGURE_DEPENDS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/ehs/*)
foreach(_entry ${_ehs_py_entries})
  get_filename_component(_name ${_entry} NAME)
  if(_name STREQUAL "__pycache__" OR _name MATCHES "^_core\\..*\\.so$")
    continue()
  endif()
  if(NOT EXISTS ${EHS_PY_PACKAGE_DIR}/${_name})
    file(CREATE_LINK ${_entry} ${EHS_PY_PACKAGE_DIR}/${_name} COPY_ON_ERROR SYMBOLIC)
  endif()
endforeach()

pybind11_add_module(ehs_python MODULE ${CMAKE_CURRENT_SOURCE_DIR}/src/bindings.cpp)
set_target_properties(ehs_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${EHS_PY_PACKAGE_DIR})
target_link_libraries(ehs_python PRIVATE ehs_studies ehs_identify)  # ehs_identify: ehs.identify
target_compile_options(ehs_python PRIVATE ${EHS_WARNINGS})
# Installed beside the pure-Python package (cmake/ehsPython.cmake); it links the static libraries,
# so it needs no RUNPATH.
install(TARGETS ehs_python LIBRARY DESTINATION ${EHS_PYTHON_INSTALL_DIR}/ehs)
