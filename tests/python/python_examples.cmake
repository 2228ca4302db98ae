# SPDX-License-Identifier: BSD-3-Clause
# The Python examples (examples/python) and the notebook, run as tests: each writes into its own
# directory under the build tree (tests/python/run_example.py checks that, and the files).
if(TARGET ehs_python)
  set(_ehs_ex ${CMAKE_SOURCE_DIR}/examples/python)
  set(_ehs_ex_out ${CMAKE_BINARY_DIR}/python_examples)
  set(_ehs_ex_run /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/python/run_example.py --source ${CMAKE_SOURCE_DIR})
  add_test(NAME python_example_fig1
    COMMAND ${_ehs_ex_run} --out ${_ehs_ex_out}/fig1 --expect fig1.png
            -- /usr/bin/python3 ${_ehs_ex}/fig1.py ${_ehs_ex_out}/fig1)
  add_test(NAME python_example_gain_study
    COMMAND ${_ehs_ex_run} --out ${_ehs_ex_out}/gain_study --expect gain_study.png --expect gain_study.md
            --rows gain_study.csv=5 -- /usr/bin/python3 ${_ehs_ex}/gain_study.py ${_ehs_ex_out}/gain_study)
  add_test(NAME python_example_montecarlo_dask
    COMMAND ${_ehs_ex_run} --out ${_ehs_ex_out}/montecarlo_dask --expect montecarlo.png --expect summary.json
            --rows runs.csv=20 -- /usr/bin/python3 ${_ehs_ex}/montecarlo_dask.py ${_ehs_ex_out}/montecarlo_dask)
  add_test(NAME python_notebook_tour
    COMMAND ${_ehs_ex_run} --out ${_ehs_ex_out}/tour --expect tour.ipynb
            -- /usr/bin/jupyter nbconvert --to notebook --execute ${_ehs_ex}/tour.ipynb --output-dir ${_ehs_ex_out}/tour)
  set_tests_properties(python_example_fig1 python_example_gain_study python_example_montecarlo_dask
    python_notebook_tour PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;EHS_SOURCE_DIR=${CMAKE_SOURCE_DIR};MPLBACKEND=Agg;PYDEVD_DISABLE_FILE_VALIDATION=1")
endif()

# The installed package (cmake --install, the ehs_installed fixture of install_consumer.cmake):
# /usr/bin/python3 imports it with no PYTHONPATH from the prefix seen as /usr/local, runs the design
# tools and executes the notebook in an empty directory (tests/python/python_install_test.py).
if(TARGET ehs_python)
  add_test(NAME python_installed_package
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/python_install_test.py ${CMAKE_BINARY_DIR}/_install
      ${EHS_PYTHON_INSTALL_DIR} ${PROJECT_VERSION})
  set_tests_properties(python_installed_package PROPERTIES FIXTURES_REQUIRED ehs_installed TIMEOUT 600
    SKIP_RETURN_CODE 77)
endif()
