#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""End-to-end tests of `ehs export` (docs/packaging.md).

usage: cli_export_test.py EHS_BINARY SOURCE_DIR CC INCLUDE_DIRS LIB_DIR [SANITIZE]
  INCLUDE_DIRS: colon-separated; LIB_DIR: where libehs_config.so and libehs_rt.so are.

A small C99 driver steps a controller through a fixed input sequence and prints every command
bit-exactly (%a). It is built three ways: from the `ehs export --format c` fragment, from
ehs_config_create_from_toml of the scenario text, from ehs_config_create_from_json of the
`ehs export --format json` output. The three must print the same lines. (That the controller of
ehs_config_create_from_toml steps bit-identically to ehs::scenario::make_controller's is
tests/config/test_config.cpp.)
"""
import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import unittest

EHS = SRC = CC = None
INCLUDES = []
LIBDIR = None
SAN = ""

DRIVER = r"""
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ehs/config/ehs_config.h"
#ifdef FROM_EXPORT
#include "exported.h"
#endif

#ifndef FROM_EXPORT
static char* slurp(const char* path) {
  FILE* f = fopen(path, "rb");
  long n;
  char* s;
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  n = ftell(f);
  fseek(f, 0, SEEK_SET);
  s = (char*)malloc((size_t)n + 1);
  if (fread(s, 1, (size_t)n, f) != (size_t)n) n = 0;
  s[n] = '\0';
  fclose(f);
  return s;
}
#endif

int main(int argc, char** argv) {
  ehs_rt_controller* c = NULL;
  char err[512] = "";
  ehs_rt_status s = EHS_RT_NULL_ARGUMENT;
  int k;
#ifdef FROM_EXPORT
  (void)argc;
  (void)argv;
  s = ehs_export_create(&c, err, sizeof err);
#else
  char* text;
  if (argc < 3) return 2;
  text = slurp(argv[2]);
  if (!text) return 2;
  if (strcmp(argv[1], "toml") == 0) s = ehs_config_create_from_toml(text, &c, err, sizeof err);
  if (strcmp(argv[1], "json") == 0) s = ehs_config_create_from_json(text, &c, err, sizeof err);
  free(text);
#endif
  if (s != EHS_RT_OK) {
    printf("create: %s: %s\n", ehs_rt_status_name(s), err);
    return 1;
  }
  for (k = 0; k < 3000; ++k) {
    ehs_rt_input in;
    ehs_rt_output out;
    ehs_rt_default_input(&in);
    in.time_s = k * 1e-3;
    in.position_m = 0.018 * sin(3.0 * in.time_s) + 1e-5 * sin(0.37 * k);
    in.load_pressure_Pa = 2.0e6 * cos(2.0 * in.time_s);
    out.struct_size = sizeof out;
    ehs_rt_step(c, &in, &out);
    printf("%d %a %a\n", (int)out.status, out.current_mA, out.reference_m);
  }
  ehs_rt_destroy(c);
  return 0;
}
"""


def ehs(*args):
    return subprocess.run([EHS, *args], capture_output=True, text=True, timeout=300)


def scenario_path(name):
    return os.path.join(SRC, "scenarios", "paper", name + ".toml")


class Export(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="ehs-export-")
        with open(self.path("driver.c"), "w") as f:
            f.write(DRIVER)

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def path(self, name):
        return os.path.join(self.tmp, name)

    def compile(self, out, *defines):
        flags = ["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror"]
        if SAN:
            flags += ["-fsanitize=" + SAN, "-fno-omit-frame-pointer"]
        cmd = [CC, *flags, *defines, "-I", self.tmp, *[f"-I{d}" for d in INCLUDES], self.path("driver.c"),
               f"-L{LIBDIR}", "-lehs_config", "-lehs_rt", f"-Wl,-rpath,{LIBDIR}", "-lm", "-o", out]
        r = subprocess.run(cmd, capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, shlex.join(cmd) + "\n" + r.stderr)
        return out

    def run_driver(self, exe, *args):
        r = subprocess.run([exe, *args], capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stdout[-2000:] + r.stderr[-2000:])
        lines = r.stdout.splitlines()
        self.assertEqual(len(lines), 3000)
        return lines

    def steps_three_ways(self, toml_path, *export_args):
        """The exported C, the JSON and the TOML text: the same commands, bit for bit."""
        header = self.path("exported.h")
        r = ehs("export", toml_path, "--format", "c", "--out", header, *export_args)
        self.assertEqual(r.returncode, 0, r.stderr)
        js = self.path("exported.json")
        r = ehs("export", toml_path, "--format", "json", "--out", js, *export_args)
        self.assertEqual(r.returncode, 0, r.stderr)
        from_c = self.run_driver(self.compile(self.path("from_c"), "-DFROM_EXPORT"))
        generic = self.compile(self.path("from_text"))
        from_json = self.run_driver(generic, "json", js)
        from_toml = self.run_driver(generic, "toml", toml_path)
        self.assertEqual(from_c, from_toml)
        self.assertEqual(from_json, from_toml)
        # Real commands, not a controller that outputs zero.
        nonzero = sum(1 for line in from_toml if float.fromhex(line.split()[1]) != 0.0)
        self.assertGreater(nonzero, 2000)
        return from_toml

    def test_experiment_1khz_c_json_toml_identical(self):
        self.steps_three_ways(scenario_path("experiment_1khz"))

    def test_every_controller_type(self):
        with open(scenario_path("experiment_1khz")) as f:
            base = f.read() + '\n[backstepping]\npressure = "observer"\n'
        seen = set()
        # Every value of controller.type (the registry's rows; all have a C ABI struct).
        keys = json.loads(ehs("keys", "--json").stdout)
        types = next(k for k in keys if k["key"] == "controller.type")["choices"]
        self.assertIn("p_vff", types)
        for t in types:
            with self.subTest(controller=t):
                p = self.path(f"{t}.toml")
                with open(p, "w") as f:
                    f.write(base.replace('type = "proposed"', f'type = "{t}"'))
                seen.add(tuple(self.steps_three_ways(p)))
        self.assertEqual(len(seen), len(types))  # every one a different controller

    def test_c_output_names_every_field_with_unit(self):
        r = ehs("export", scenario_path("experiment_1khz"), "--format", "c", "--name", "axis1")
        self.assertEqual(r.returncode, 0, r.stderr)
        text = r.stdout
        self.assertIn("static const ehs_rt_params axis1 = {", text)
        self.assertIn(".struct_size = sizeof(ehs_rt_params),", text)
        self.assertIn(".m_kg = 10.0, /* [kg] plant.m */", text)
        self.assertIn(".sample_time_s = 0.001, /* [s] axis.sample_time_s */", text)
        self.assertIn("axis1_create(", text)
        for line in text.splitlines():
            if line.startswith("    .") and "struct_size" not in line:
                self.assertRegex(line, r"^    \.\w+ = [^,]+, /\* \[[^\]]+\] .+ \*/$")

    def test_set_overrides_and_json_values_units(self):
        r = ehs("export", scenario_path("experiment_1khz"), "--format", "json", "--set", "controller.k1=250")
        self.assertEqual(r.returncode, 0, r.stderr)
        d = json.loads(r.stdout)
        self.assertEqual(d["controller"]["k1"], 250.0)
        self.assertEqual(d["controller"]["type"], "proposed")
        self.assertEqual(d["plant"]["m"], 10.0)
        self.assertEqual(d["units"]["plant.m"], "kg")
        self.assertEqual(d["units"]["axis.sample_time_s"], "s")
        self.assertNotIn("sim", d)
        for sec, keys in d.items():
            if sec == "units":
                continue
            for k in keys:
                self.assertIn(f"{sec}.{k}", d["units"])

    def test_bad_value_is_the_run_message_and_nothing_is_written(self):
        with open(scenario_path("experiment_1khz")) as f:
            bad = f.read().replace("m = 10.0", "m = -1.0", 1)
        p = self.path("bad.toml")
        with open(p, "w") as f:
            f.write(bad)
        out = self.path("out.h")
        with open(out, "w") as f:
            f.write("previous")
        r = ehs("export", p, "--format", "c", "--out", out)
        self.assertEqual(r.returncode, 2)
        self.assertEqual(r.stderr.strip(), f"ehs: error: {p}: plant.m: must be finite and > 0 (got -1)")
        run = ehs("run", p, "--out", self.path("run"))
        self.assertEqual(run.stderr, r.stderr)
        with open(out) as f:
            self.assertEqual(f.read(), "previous")
        self.assertEqual(sorted(os.listdir(self.tmp)), ["bad.toml", "driver.c", "out.h"])

    def test_atomic_replace_and_bad_options(self):
        out = self.path("p.json")
        with open(out, "w") as f:
            f.write("old")
        r = ehs("export", scenario_path("experiment_1khz"), "--format", "json", "--out", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(out) as f:
            json.load(f)
        self.assertEqual(sorted(os.listdir(self.tmp)), ["driver.c", "p.json"])  # no temporary left
        r = ehs("export", scenario_path("experiment_1khz"), "--format", "c", "--name", "9x")
        self.assertEqual(r.returncode, 2)
        self.assertIn("--name: must be a C identifier", r.stderr)
        r = ehs("export", scenario_path("experiment_1khz"), "--format", "xml")
        self.assertEqual(r.returncode, 2)
        r = ehs("export", scenario_path("experiment_1khz"), "--format", "c", "--out", self.path("no/such/dir/x.h"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("does not exist", r.stderr)


if __name__ == "__main__":
    EHS, SRC, CC = sys.argv[1], sys.argv[2], sys.argv[3]
    INCLUDES = [d for d in sys.argv[4].split(":") if d]
    LIBDIR = sys.argv[5]
    SAN = sys.argv[6] if len(sys.argv) > 6 else ""
    unittest.main(argv=[sys.argv[0], "-v"])
