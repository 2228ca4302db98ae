#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The licence line at the top of every source file (LICENSE: BSD-3-Clause).

    scripts/spdx_headers.py --check [ROOT]   # exit 1 listing the files without it
    scripts/spdx_headers.py --write [ROOT]   # add it where missing (after a #! line)

Source files: C/C++ (.c .h .cpp .hpp .inc, as /* ... */ in C files and headers, // in C++),
Python (.py .pyi), shell (.sh) and CMake (.cmake, CMakeLists.txt), in the folders below. The
generated C ABI files (include/ehs/rt/ehs_rt_params.h, src/rt/c_abi/c_abi_table.inc and
c_abi_functions.inc, src/config/c_abi_config.inc) get the line from
their generator, tools/gen_c_abi.cpp.
"""
import os
import sys

LICENSE_ID = "BSD-3-Clause"
TAG = "SPDX-License-Identifier: " + LICENSE_ID
FOLDERS = ("apps", "bench", "cmake", "examples", "fuzz", "include", "python", "scripts", "src", "tests", "tools")
SKIP_DIRS = {"__pycache__", "corpus", "data", ".ipynb_checkpoints"}
C_STYLE = (".c", ".h")
CXX_STYLE = (".cpp", ".hpp", ".inc")
HASH_STYLE = (".py", ".pyi", ".sh", ".cmake")


def comment(path):
    """The licence line as a comment of the file's language, or None for a file it does not cover."""
    name = os.path.basename(path)
    if name.endswith(C_STYLE):
        return f"/* {TAG} */"
    if name.endswith(CXX_STYLE):
        return f"// {TAG}"
    if name.endswith(HASH_STYLE) or name == "CMakeLists.txt":
        return f"# {TAG}"
    return None


def source_files(root):
    top = os.path.join(root, "CMakeLists.txt")
    if os.path.exists(top):
        yield top
    for folder in FOLDERS:
        for base, dirs, files in os.walk(os.path.join(root, folder)):
            dirs[:] = sorted(d for d in dirs if d not in SKIP_DIRS and not d.startswith("build"))
            for f in sorted(files):
                path = os.path.join(base, f)
                if comment(path) is not None and not os.path.islink(path):
                    yield path


def has_tag(lines):
    """The tag on the first line, or on the second after a #! line."""
    head = lines[1:2] if lines[:1] and lines[0].startswith("#!") else lines[:1]
    return any(TAG in line for line in head)


def main(argv):
    if len(argv) < 2 or argv[1] not in ("--check", "--write"):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    root = argv[2] if len(argv) > 2 else os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    missing = []
    for path in source_files(root):
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
        lines = text.splitlines(keepends=True)
        if has_tag(lines):
            continue
        if argv[1] == "--check":
            missing.append(os.path.relpath(path, root))
            continue
        at = 1 if lines and lines[0].startswith("#!") else 0
        lines.insert(at, comment(path) + "\n")
        with open(path, "w", encoding="utf-8") as fh:
            fh.write("".join(lines))
        print("added:", os.path.relpath(path, root))
    if missing:
        print(f"{len(missing)} source files do not start with '{TAG}' "
              f"(scripts/spdx_headers.py --write adds it):", file=sys.stderr)
        for m in missing:
            print("  " + m, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
