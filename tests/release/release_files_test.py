#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""The files that let other people reuse and cite ehs (CONTRIBUTING.md, "Licence").

usage: release_files_test.py SOURCE_DIR PROJECT_VERSION

LICENSE is the BSD-3-Clause text; every source file starts with its SPDX line
(scripts/spdx_headers.py --check), and the check fails on a file without it; CITATION.cff is valid
YAML with the fields the Citation File Format requires, the project's version and the paper's title
as a reference; CHANGELOG.md has a section for the version.
"""
import os
import subprocess
import sys
import tempfile
import unittest

SRC = VERSION = None
PAPER_TITLE = ("Nonlinear Control with High Gain Extended State Observer for Position Tracking of "
               "Electro-hydraulic Systems")


def spdx(*args):
    return subprocess.run([sys.executable, os.path.join(SRC, "scripts", "spdx_headers.py"), *args],
                          capture_output=True, text=True)


class Licence(unittest.TestCase):
    def test_license_is_bsd_3_clause(self):
        with open(os.path.join(SRC, "LICENSE")) as fh:
            text = fh.read()
        self.assertTrue(text.startswith("BSD 3-Clause License"))
        self.assertIn("Neither the name of the copyright holder nor the names of its", text)
        self.assertIn("BSD-3-Clause", open(os.path.join(SRC, "CONTRIBUTING.md")).read())

    def test_every_source_file_has_the_spdx_line(self):
        r = spdx("--check", SRC)
        self.assertEqual(r.returncode, 0, r.stderr)

    def test_check_names_a_file_without_it_and_write_adds_it(self):
        with tempfile.TemporaryDirectory() as d:
            os.makedirs(os.path.join(d, "src", "rt"))
            os.makedirs(os.path.join(d, "scripts"))
            good = os.path.join(d, "src", "rt", "good.cpp")
            bad = os.path.join(d, "src", "rt", "bad.hpp")
            tool = os.path.join(d, "scripts", "tool.py")
            with open(good, "w") as fh:
                fh.write("// SPDX-License-Identifier: BSD-3-Clause\nint x;\n")
            with open(bad, "w") as fh:
                fh.write("#pragma once\n")
            with open(tool, "w") as fh:
                fh.write("#!/usr/bin/python3\nprint(1)\n")
            r = spdx("--check", d)
            self.assertEqual(r.returncode, 1)
            self.assertIn(os.path.join("src", "rt", "bad.hpp"), r.stderr)
            self.assertIn(os.path.join("scripts", "tool.py"), r.stderr)
            self.assertNotIn("good.cpp", r.stderr)
            self.assertEqual(spdx("--write", d).returncode, 0)
            self.assertEqual(spdx("--check", d).returncode, 0)
            with open(bad) as fh:
                self.assertEqual(fh.read(), "// SPDX-License-Identifier: BSD-3-Clause\n#pragma once\n")
            with open(tool) as fh:  # after the #! line, which must stay first
                self.assertEqual(fh.read(), "#!/usr/bin/python3\n# SPDX-License-Identifier: BSD-3-Clause\nprint(1)\n")


class Citation(unittest.TestCase):
    def test_citation_cff(self):
        import yaml
        with open(os.path.join(SRC, "CITATION.cff")) as fh:
            cff = yaml.safe_load(fh)
        for key in ("cff-version", "message", "title", "authors", "version", "license", "type"):
            self.assertIn(key, cff)
        self.assertEqual(cff["cff-version"], "1.2.0")
        self.assertEqual(str(cff["version"]), VERSION)
        self.assertEqual(cff["license"], "BSD-3-Clause")
        self.assertTrue(all("name" in a or "family-names" in a for a in cff["authors"]))
        refs = cff["references"]
        self.assertEqual([r["title"] for r in refs], [PAPER_TITLE])
        for r in refs:
            self.assertIn("type", r)
            self.assertTrue(r["authors"])
        # The same title in the README, which names the paper.
        self.assertIn(PAPER_TITLE, open(os.path.join(SRC, "README.md")).read().replace("\n", " "))


class Changelog(unittest.TestCase):
    def test_has_the_version(self):
        with open(os.path.join(SRC, "CHANGELOG.md")) as fh:
            text = fh.read()
        self.assertIn("## [Unreleased]", text)
        self.assertIn(f"## [{VERSION}]", text)


if __name__ == "__main__":
    SRC, VERSION = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0], "-v"])
