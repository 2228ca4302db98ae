# SPDX-License-Identifier: BSD-3-Clause
# The Python module (python/ehs, ehs._core): pytest of tests/python/test_python.py against the CLI.
ehs_pytest(python test_python.py 600)
# ehs.tune / check / montecarlo / sweep against the CLI's files, and Monte Carlo on a local Dask cluster.
ehs_pytest(python_design_tools test_design_tools.py 600)
# The two-chamber plant from Python (tests/python/test_two_chamber.py).
ehs_pytest(python_two_chamber test_two_chamber.py 300)
# ehs.replay: the same files as `ehs replay` (tests/python/test_replay.py).
ehs_pytest(python_replay test_replay.py 300)
