#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""One version everywhere (CONTRIBUTING.md, "Versions"; include/ehs/rt/ehs_rt.h, "TWO VERSIONS").

usage: version_test.py PROJECT_VERSION EHS_BINARY PREFIX LIBDIR CC SOURCE_DIR [SANITIZE]
  PREFIX: a fresh install of this build (the ehs_pkg_install fixture); LIBDIR relative to it.

project(VERSION) of CMakeLists.txt (given by CMake) equals `ehs --version`, `ehs.__version__`
(of the Python package, imported by the interpreter as ctest runs it), the installed shared
libraries' file versions and SONAMEs (libehs_rt.so.MAJOR), the three .pc files'
`pkg-config --modversion`, ehs_rt_library_version() of the installed libehs_rt.so as a C program
built with `pkg-config --cflags --libs ehs-rt` prints it, and CITATION.cff. The C ABI's major
version is one above the library's major version (ehs_rt.h).
"""
import os
import re
import subprocess
import sys
import tempfile
import unittest

VERSION = EHS = PREFIX = LIBDIR = CC = SRC = None
SAN = ""

C_PROGRAM = r"""
#include <stdio.h>
#include "ehs/rt/ehs_rt.h"
int main(void) {
  printf("%s %u %u\n", ehs_rt_library_version(), (unsigned)(ehs_rt_abi_version() >> 16),
         (unsigned)(ehs_rt_abi_version() & 0xffffu));
  return (ehs_rt_abi_version() >> 16) == (EHS_RT_ABI_VERSION >> 16) ? 0 : 1;
}
"""


def run(cmd, env=None, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, **kw)
    if r.returncode != 0:
        raise AssertionError(f"{cmd} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
    return r.stdout


def pc_env():
    env = dict(os.environ)
    env["PKG_CONFIG_PATH"] = os.path.join(PREFIX, LIBDIR, "pkgconfig")
    return env


class Version(unittest.TestCase):
    def major(self):
        return VERSION.split(".")[0]

    def test_form(self):
        self.assertRegex(VERSION, r"^0\.[0-9]+\.[0-9]+$")

    def test_cli(self):
        self.assertEqual(run([EHS, "--version"]).strip(), VERSION)

    def test_python(self):
        out = run([sys.executable, "-c", "import ehs; print(ehs.__version__)"], cwd=tempfile.gettempdir())
        self.assertEqual(out.strip(), VERSION)

    def test_shared_libraries(self):
        for lib in ("libehs_rt", "libehs_config"):
            real = os.path.join(PREFIX, LIBDIR, f"{lib}.so.{VERSION}")
            self.assertTrue(os.path.isfile(real), real)
            soname = re.search(r"SONAME\s+(\S+)", run(["objdump", "-p", real])).group(1)
            self.assertEqual(soname, f"{lib}.so.{self.major()}")
            self.assertEqual(os.path.realpath(os.path.join(PREFIX, LIBDIR, soname)), real)

    def test_pkg_config(self):
        for pc in ("ehs-rt", "ehs-config", "ehs"):
            self.assertEqual(run(["pkg-config", "--modversion", pc], env=pc_env()).strip(), VERSION, pc)

    def test_c_abi_query(self):
        flags = run(["pkg-config", "--cflags", "--libs", "ehs-rt"], env=pc_env()).split()
        with tempfile.TemporaryDirectory() as d:
            src, exe = os.path.join(d, "v.c"), os.path.join(d, "v")
            with open(src, "w") as fh:
                fh.write(C_PROGRAM)
            san = [f"-fsanitize={SAN}"] if SAN else []
            run([CC, "-std=c99", "-Wall", "-Werror", *san, src, *flags, "-o", exe])
            env = dict(os.environ)
            env.pop("LD_LIBRARY_PATH", None)  # found through the RUNPATH that ehs-rt.pc gives
            version, abi_major, abi_minor = run([exe], env=env).split()
        self.assertEqual(version, VERSION)
        self.assertEqual(int(abi_major), int(self.major()) + 1)
        self.assertGreaterEqual(int(abi_minor), 4)

    def test_citation(self):
        with open(os.path.join(SRC, "CITATION.cff")) as fh:
            self.assertRegex(fh.read(), rf"(?m)^version: {re.escape(VERSION)}$")


if __name__ == "__main__":
    VERSION, EHS, PREFIX, LIBDIR, CC, SRC = sys.argv[1:7]
    SAN = sys.argv[7] if len(sys.argv) > 7 else ""
    unittest.main(argv=[sys.argv[0], "-v"])
