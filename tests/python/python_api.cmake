# SPDX-License-Identifier: BSD-3-Clause
# The package as Python users expect it (tests/python/test_python_api.py): __version__, data_path(),
# ehs.plot from a Result, __dir__, numpydoc docstrings with examples.
ehs_pytest(python_api test_python_api.py 300 "EHS_VERSION=${PROJECT_VERSION}" "MPLBACKEND=Agg")
# ehs.Controller with the whole C ABI input and output (tests/python/test_python_controller.py).
ehs_pytest(python_controller test_python_controller.py 300)
