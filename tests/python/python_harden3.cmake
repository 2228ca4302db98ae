# SPDX-License-Identifier: BSD-3-Clause
# The Python door's option rules and Ctrl-C during long calls (tests/python/test_harden3.py).
ehs_pytest(python_harden3 test_harden3.py 600)
