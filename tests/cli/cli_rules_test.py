# SPDX-License-Identifier: BSD-3-Clause
"""Every described setting that has a rule, broken once through `ehs run --set`.

Generated from `ehs keys --json` (the field descriptions): for each key, one value that violates
its rule. Each must be refused with exit code 2, before anything is written, by a message that
names the key, the rule and the offending value.

usage: cli_rules_test.py EHS SOURCE_DIR
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

EHS, SRC = sys.argv[1], sys.argv[2]
BASE = os.path.join(SRC, "scenarios", "paper", "experiment_1khz.toml")  # sampled: every rule applies


def fmt(x):
    """The shortest text that reads back to x (what ehs prints)."""
    return str(int(x)) if float(x).is_integer() else repr(float(x))


def violation(k):
    """(value for --set, the value as the message shows it) or None if the key has no rule."""
    kind = k["kind"]
    if kind in ("number", "integer"):
        lo, hi = k.get("lo"), k.get("hi")
        if lo is not None:
            bad = lo if not k["lo_closed"] else lo - 1
        elif hi is not None:
            bad = hi if not k["hi_closed"] else hi + 1
        else:
            return ("nan", "nan") if kind == "number" else None
        if kind == "integer" or float(bad).is_integer():
            bad = int(bad)
        return (str(bad), fmt(bad))
    if kind == "boolean":
        return ("3", "3")
    if kind == "choice":
        return ("no_such_choice", "no_such_choice")
    if kind == "text" and k["text_rule"] == "file_name":
        return ("'..'", "..")
    if kind == "text" and k["text_rule"] == "list":
        return ("no_such_controller", "no_such_controller")
    return None


class EveryRule(unittest.TestCase):
    def test_every_rule_is_refused_naming_key_rule_and_value(self):
        keys = json.loads(subprocess.run([EHS, "keys", "--json"], capture_output=True, text=True, check=True).stdout)
        self.assertGreater(len(keys), 90)
        checked = 0
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "out")
            for k in keys:
                v = violation(k)
                if v is None:
                    continue
                value, shown = v
                with self.subTest(key=k["key"], value=value):
                    r = subprocess.run([EHS, "run", BASE, "--set", f"{k['key']}={value}", "--out", out],
                                       capture_output=True, text=True, timeout=60)
                    self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
                    msg = r.stderr
                    self.assertIn(k["key"], msg)
                    self.assertIn(shown, msg)
                    if k["kind"] == "text" and k["text_rule"] == "list":
                        self.assertIn("one of:", msg)  # the rule of a list: names of the registry
                    else:
                        self.assertIn(k["rule"], msg)
                    self.assertFalse(os.path.exists(out), "a refused run wrote " + out)
                    checked += 1
        self.assertGreater(checked, 80)


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0]])
