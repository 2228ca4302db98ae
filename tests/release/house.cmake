# SPDX-License-Identifier: BSD-3-Clause
# The house rules of the source tree: file and function lengths, a test per public header, no
# Boost or SUNDIALS in public headers, includes only down the layers (tests/release/house_test.py).
add_test(NAME house COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/house_test.py ${CMAKE_SOURCE_DIR})
