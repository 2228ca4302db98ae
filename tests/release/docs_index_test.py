#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""docs/README.md is the index of the docs: it links every file of docs/, and every link it has
(and the top-level README's relative links) names a file that exists.

usage: docs_index_test.py SOURCE_DIR
"""
import os
import re
import sys
import unittest

SRC = None
LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")


def links(path):
    with open(path, encoding="utf-8") as fh:
        return [m.group(1) for m in LINK.finditer(fh.read()) if "://" not in m.group(1)]


class DocsIndex(unittest.TestCase):
    def test_index_links_every_doc(self):
        docs = os.path.join(SRC, "docs")
        linked = {os.path.normpath(l) for l in links(os.path.join(docs, "README.md"))}
        missing = sorted(f for f in os.listdir(docs) if f.endswith(".md") and f != "README.md" and f not in linked)
        self.assertEqual(missing, [], "docs/README.md does not link these docs")

    def test_links_resolve(self):
        for page in (os.path.join(SRC, "docs", "README.md"), os.path.join(SRC, "README.md")):
            for l in links(page):
                with self.subTest(page=os.path.relpath(page, SRC), link=l):
                    self.assertTrue(os.path.exists(os.path.join(os.path.dirname(page), l)), l)

    def test_readme_points_to_the_index(self):
        self.assertIn("docs/README.md", open(os.path.join(SRC, "README.md"), encoding="utf-8").read())


if __name__ == "__main__":
    SRC = sys.argv[1]
    unittest.main(argv=[sys.argv[0], "-v"])
