#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""The house rules of the source tree (docs/architecture.md, tests/README.md):

- no file over 400 lines and no function over 80 lines in src/ and apps/ (the generated C ABI
  files aside: they are .h/.inc files written by tools/gen_c_abi);
- every public header has a test file named after it (tests/<library>/test_<name>.cpp, or
  test_<library>_<name>.cpp) or a row in tests/README.md, and every row there names an existing
  header that has no test file of its own;
- no public header includes Boost or SUNDIALS;
- each library includes only the public headers of itself and the libraries below it.

Usage: house_test.py SOURCE_DIR."""
import glob
import os
import re
import sys
import unittest

SRC = None
MAX_FILE_LINES = 400
MAX_FUNCTION_LINES = 80
# What each library may include (itself aside): the layers of docs/architecture.md.
BELOW = {
    "model": [],
    "rt": ["model"],
    "sim": ["rt", "model"],
    "analysis": ["sim", "rt", "model"],
    "config": ["rt", "model"],
    "scenario": ["config", "analysis", "sim", "rt", "model"],
    "results": ["scenario", "config", "analysis", "sim", "rt", "model"],
    "studies": ["results", "scenario", "config", "analysis", "sim", "rt", "model"],
    "identify": ["studies", "results", "scenario", "config", "analysis", "sim", "rt", "model"],
}


def strip_comments_and_strings(text):
    """The text with comments, string and character literals blanked (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
            continue
        m = re.match(r'R"([^(\s]*)\(', text[i:i + 20])
        if m and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            end = text.find(")" + m.group(1) + '"', i)
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append('""' + "\n" * text.count("\n", i, j))
            i = j
            continue
        c = text[i]
        if c in "\"'" and not (c == "'" and i > 0 and text[i - 1].isalnum()):  # 1'000 digit separators
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
            continue
        out.append(c)
        i += 1
    return "".join(out)


def function_lengths(text):
    """[(first line, lines)] of every function body at namespace or class scope (lambdas and
    blocks inside a function count as part of it)."""
    lines = strip_comments_and_strings(text).split("\n")
    stack, found = [], []
    for ln, line in enumerate(lines, 1):
        for col, ch in enumerate(line):
            if ch == "{":
                head = " ".join(x.strip() for x in lines[max(0, ln - 4):ln - 1]) + " " + line[:col]
                kind = "block"
                if any(k == "fn" for k, _ in stack):
                    kind = "inner"
                elif re.search(r"\bnamespace\b[^;{}]*$", head) or re.search(r'extern\s*""\s*$', head):
                    kind = "ns"
                elif re.search(r"\b(struct|class|union|enum)\b[^;{}()]*$", head):
                    kind = "class"
                elif re.search(r"\)\s*(const|noexcept|override|final|mutable|->\s*[\w:<>,\s&*]+|\s)*$", head):
                    kind = "fn"
                stack.append((kind, ln))
            elif ch == "}" and stack:
                kind, start = stack.pop()
                if kind == "fn":
                    found.append((start, ln - start + 1))
    return found


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def sources():
    files = []
    for top in ("src", "apps"):
        files += glob.glob(os.path.join(SRC, top, "**", "*.cpp"), recursive=True)
        files += glob.glob(os.path.join(SRC, top, "**", "*.hpp"), recursive=True)
    return sorted(files)


def public_headers():
    return sorted(os.path.relpath(h, os.path.join(SRC, "include"))
                  for ext in ("hpp", "h") for h in glob.glob(os.path.join(SRC, "include", "ehs", "*", "*." + ext)))


class Scanner(unittest.TestCase):
    """The function scanner finds what the rule is about (otherwise the rule proves nothing)."""

    def test_a_long_function_is_found(self):
        body = "\n".join(f"  x += {i};  // }} in a comment" for i in range(90))
        text = ("namespace a {\nstruct S {\n  int f() const {\n    return 1;\n  }\n};\n"
                "int g(int x) {\n  auto l = [&] { return \"}\"; };\n" + body + "\n  return x;\n}\n}  // namespace a\n")
        lengths = function_lengths(text)
        self.assertIn((3, 3), lengths)
        self.assertEqual(max(n for _, n in lengths), 94)
        self.assertEqual(len(lengths), 2)


class House(unittest.TestCase):
    def test_no_file_over_400_lines(self):
        long = [f"{os.path.relpath(f, SRC)}: {n} lines" for f in sources()
                if (n := read(f).count("\n")) > MAX_FILE_LINES]
        self.assertEqual(long, [], f"files over {MAX_FILE_LINES} lines")

    def test_no_function_over_80_lines(self):
        long = []
        for f in sources():
            for start, n in function_lengths(read(f)):
                if n > MAX_FUNCTION_LINES:
                    long.append(f"{os.path.relpath(f, SRC)}:{start}: {n} lines")
        self.assertEqual(long, [], f"functions over {MAX_FUNCTION_LINES} lines")

    def test_every_public_header_is_tested_or_listed(self):
        readme = read(os.path.join(SRC, "tests", "README.md"))
        listed = set(re.findall(r"^\| `(ehs/[\w/]+\.h(?:pp)?)` \|", readme, re.M))
        headers = public_headers()
        named = set()
        for h in headers:
            lib, name = h.split("/")[1], os.path.splitext(os.path.basename(h))[0]
            if glob.glob(os.path.join(SRC, "tests", "*", f"test_{name}.cpp")) or \
               glob.glob(os.path.join(SRC, "tests", "*", f"test_{lib}_{name}.cpp")):
                named.add(h)
        self.assertEqual([h for h in headers if h not in named and h not in listed], [],
                         "public headers with no test file named after them and no row in tests/README.md")
        self.assertEqual(sorted(listed - (set(headers) - named)), [],
                         "rows of tests/README.md for a header that has its own test file or does not exist")

    def test_no_public_header_includes_boost_or_sundials(self):
        bad = []
        for h in public_headers():
            for line in read(os.path.join(SRC, "include", h)).split("\n"):
                if re.match(r"\s*#\s*include\s*[<\"](boost|sundials|cvode|nvector|sunmatrix|sunlinsol)/", line):
                    bad.append(f"{h}: {line.strip()}")
        self.assertEqual(bad, [])

    def test_each_library_includes_only_the_libraries_below_it(self):
        bad = []
        for lib, below in BELOW.items():
            files = glob.glob(os.path.join(SRC, "src", lib, "*.*")) + glob.glob(os.path.join(SRC, "include", "ehs", lib, "*.*"))
            self.assertTrue(files, f"no files for the library {lib}")
            for f in files:
                for ln, line in enumerate(read(f).split("\n"), 1):
                    m = re.match(r'\s*#\s*include\s*"ehs/(\w+)/', line)
                    if m and m.group(1) != lib and m.group(1) not in below:
                        bad.append(f"{os.path.relpath(f, SRC)}:{ln}: {lib} includes ehs/{m.group(1)}/")
        libs = {d for d in os.listdir(os.path.join(SRC, "src")) if os.path.isdir(os.path.join(SRC, "src", d))}
        self.assertEqual(sorted(libs - set(BELOW)), [], "a library of src/ missing from the layer table")
        self.assertEqual(bad, [])


if __name__ == "__main__":
    SRC = sys.argv.pop(1)
    unittest.main(verbosity=1)
