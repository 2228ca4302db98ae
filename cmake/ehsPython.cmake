# SPDX-License-Identifier: BSD-3-Clause
# Where the Python package ehs is installed (docs/python.md, "Installing"): into the interpreter's
# own package directory under the prefix, so that after `cmake --install build --prefix /usr/local`
# `/usr/bin/python3 -c "import ehs"` works with no PYTHONPATH (Debian's python3 searches
# /usr/local/lib/python3.X/dist-packages). EHS_PYTHON_INSTALL_DIR is relative to the prefix.
# The package finds the shipped scenarios through a relative path written beside it (_paths.py),
# so the prefix can be moved. Included from the top-level CMakeLists.txt inside EHS_BUILD_APPS.
include(GNUInstallDirs)
if(NOT DEFINED EHS_PYTHON_INSTALL_DIR)
  set(_ehs_py_exe ${Python_EXECUTABLE})
  if(NOT _ehs_py_exe)
    find_program(_ehs_py_exe NAMES python3)
  endif()
  set(_ehs_py_dir lib/python3/dist-packages)
  if(_ehs_py_exe)
    # Debian's python3 searches <prefix>/lib/python3.X/dist-packages for /usr/local; others site-packages.
    execute_process(COMMAND ${_ehs_py_exe} -c
      "import sys; v = sys.version_info; d = 'dist-packages' if any(p.endswith('dist-packages') for p in sys.path) else 'site-packages'; print(f'lib/python{v[0]}.{v[1]}/{d}')"
      OUTPUT_VARIABLE _ehs_py_out OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _ehs_py_rc)
    if(_ehs_py_rc EQUAL 0 AND _ehs_py_out)
      set(_ehs_py_dir ${_ehs_py_out})
    endif()
  endif()
  set(EHS_PYTHON_INSTALL_DIR ${_ehs_py_dir} CACHE STRING
    "Where the Python package ehs is installed, relative to the prefix (the interpreter's package directory)")
endif()

# The package's data: the scenarios (share/ehs/scenarios). Build tree: the source tree's.
set(EHS_PY_DATA_DIR "${CMAKE_SOURCE_DIR}/scenarios")
set(EHS_PY_DATA_RELATIVE False)
configure_file(${CMAKE_SOURCE_DIR}/cmake/_paths.py.in ${CMAKE_BINARY_DIR}/python/ehs/_paths.py @ONLY)
file(RELATIVE_PATH EHS_PY_DATA_DIR "/p/${EHS_PYTHON_INSTALL_DIR}/ehs" "/p/${CMAKE_INSTALL_DATADIR}/ehs/scenarios")
set(EHS_PY_DATA_RELATIVE True)
configure_file(${CMAKE_SOURCE_DIR}/cmake/_paths.py.in ${CMAKE_BINARY_DIR}/python-install/_paths.py @ONLY)

install(DIRECTORY python/ehs DESTINATION ${EHS_PYTHON_INSTALL_DIR} PATTERN __pycache__ EXCLUDE)
install(FILES ${CMAKE_BINARY_DIR}/python/ehs/_version.py ${CMAKE_BINARY_DIR}/python-install/_paths.py
  DESTINATION ${EHS_PYTHON_INSTALL_DIR}/ehs)
