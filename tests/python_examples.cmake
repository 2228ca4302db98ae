# SPDX-License-Identifier: BSD-3-Clause
# The Python examples (examples/python) and the notebook, run as tests: each writes into its own
# directory under the build tree (python/tests/run_example.py checks that, and the files).
if(TARGET ehs_python)
  set(_ehs_ex ${CMAKE_SOURCE_DIR}/examples/python)
  set(_ehs_ex_out ${CMAKE_BINARY_DIR}/python_examples)
  set(_ehs_ex_run /usr/bin/python3 ${CMAKE_SOURCE_DIR}/python/tests/run_example.py --source ${CMAKE_SOURCE_DIR})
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
# imported from <prefix>/share/ehs/python, not the build tree, and the design tools work from it.
if(TARGET ehs_python)
  set(_ehs_py_prefix ${CMAKE_BINARY_DIR}/_install)
  add_test(NAME python_installed_package
    COMMAND /usr/bin/python3 -c "import ehs, ehs._core; p = '${_ehs_py_prefix}/share/ehs/python/ehs/'; assert ehs.__file__.startswith(p) and ehs._core.__file__.startswith(p), (ehs.__file__, ehs._core.__file__); df, s = ehs.montecarlo('${CMAKE_SOURCE_DIR}/scenarios/paper/experiment_1khz_fast.toml', runs=4, seed=1, threads=2); sw = ehs.sweep('${CMAKE_SOURCE_DIR}/scenarios/paper/fig1_sine.toml', 'controller.k4', [0, 1]); assert len(df) == 4 and s['outcomes']['ok'] == 4 and list(sw['outcome']) == ['ok', 'ok']; print('installed ehs ok')")
  set_tests_properties(python_installed_package PROPERTIES FIXTURES_REQUIRED ehs_installed TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${_ehs_py_prefix}/share/ehs/python" PASS_REGULAR_EXPRESSION "installed ehs ok")
endif()
