#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Third hardening round of the ehs command line: a study (montecarlo, sweep, replay) with no
completed run exits 3, never 0; every --out and --json is checked before any work; a device, FIFO
or socket given as an output is refused by name and left as it was; options out of their range
exit 2 naming the option; no JSON the tools write holds an inf/nan token.
Usage: cli_harden3_test.py EHS_BINARY SOURCE_DIR."""
import json
import math
import os
import shutil
import socket
import stat
import subprocess
import sys
import tempfile
import unittest

EHS = None
SRC = None


def scenario(name):
    return os.path.join(SRC, "scenarios", "paper", name + ".toml")


# Every draw of table2 with this leakage stops on the integrator step budget (cli_harden_test.py).
STOPS = ["--set", "plant.Cil=1e-3", "--set", "sim.duration_s=0.05"]


def strict_json(path):
    """Parses a JSON file as a strict parser would: inf, -inf and nan tokens are errors."""
    def refuse(token):
        raise ValueError(f"{path}: the token {token} is not JSON")
    with open(path) as f:
        return json.load(f, parse_constant=refuse)


def json_files(root):
    for d, _, files in os.walk(root):
        for n in files:
            if n.endswith(".json"):
                yield os.path.join(d, n)


class Harden3(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="ehs-harden3-")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def ehs(self, *args, timeout=300):
        return subprocess.run([EHS, *args], capture_output=True, text=True, timeout=timeout)

    def path(self, name):
        return os.path.join(self.tmp, name)

    def assert_all_json_strict(self, root):
        for p in json_files(root):
            strict_json(p)

    # Studies whose every run failed exit 3, with the result written.
    def test_montecarlo_with_no_completed_draw_exits_3(self):
        out = self.path("mc")
        r = self.ehs("montecarlo", scenario("table2"), *STOPS, "--runs", "3", "--threads", "1", "--no-plots",
                     "--out", out)
        self.assertEqual(r.returncode, 3, r.stderr + r.stdout)
        self.assertIn("no draw completed", r.stderr)
        self.assertTrue(os.path.exists(os.path.join(out, "summary.md")))
        self.assert_all_json_strict(out)

    def test_sweep_with_no_completed_run_exits_3(self):
        out = self.path("sw")
        r = self.ehs("sweep", scenario("table2"), *STOPS, "--key", "controller.k4", "--values", "0.5,1",
                     "--threads", "1", "--no-plots", "--out", out)
        self.assertEqual(r.returncode, 3, r.stderr + r.stdout)
        self.assertIn("no run of the sweep completed", r.stderr)
        self.assertTrue(os.path.exists(os.path.join(out, "sweep.csv")))

    def test_sweep_into_its_own_result_again(self):
        out = self.path("sw2")
        for _ in range(2):
            r = self.ehs("sweep", scenario("fig1_sine"), "--set", "sim.duration_s=0.2", "--key", "controller.k4",
                         "--values", "1", "--threads", "1", "--no-plots", "--out", out)
            self.assertEqual(r.returncode, 0, r.stderr)

    def test_sweep_of_one_key_twice_is_refused(self):
        r = self.ehs("sweep", scenario("fig1_sine"), "--key", "controller.kappa", "--values", "0.3", "--key2",
                     "controller.kappa", "--values2", "0.4,0.5", "--no-plots", "--out", self.path("sw3"))
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("--key2 controller.kappa: the same key as --key", r.stderr)
        self.assertFalse(os.path.exists(self.path("sw3")))

    def test_replay_where_every_sample_is_rejected_exits_3(self):
        log = self.path("nan.csv")
        with open(log, "w") as f:
            f.write("time_s,position_m\n" + "".join(f"{k * 1e-3},nan\n" for k in range(50)))
        out = self.path("rp")
        r = self.ehs("replay", log, "--scenario", scenario("experiment_1khz"), "--out", out)
        self.assertEqual(r.returncode, 3, r.stderr + r.stdout)
        self.assertIn("rejected every sample", r.stderr)
        with open(os.path.join(out, "replay.csv")) as f:
            text = f.read()
        self.assertNotIn("nan", text.lower())
        self.assertNotIn("inf", text.lower())
        self.assert_all_json_strict(out)

    def test_replay_of_an_infinite_cell_is_refused(self):
        log = self.path("inf.csv")
        with open(log, "w") as f:
            f.write("time_s,position_m\n0,0\n0.001,inf\n")
        r = self.ehs("replay", log, "--scenario", scenario("experiment_1khz"), "--out", self.path("rp2"))
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("line 3, column 'position_m': 'inf' is infinite", r.stderr)

    def test_replay_with_some_nan_cells_writes_no_nan(self):
        log = self.path("some.csv")
        with open(log, "w") as f:
            f.write("time_s,position_m\n" + "".join(f"{k * 1e-3},{'nan' if k == 3 else 0}\n" for k in range(20)))
        out = self.path("rp3")
        r = self.ehs("replay", log, "--scenario", scenario("experiment_1khz"), "--out", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "replay.csv")) as f:
            self.assertNotIn("nan", f.read())

    # --out is checked before any work.
    def test_montecarlo_and_sweep_check_out_first(self):
        for args in (["montecarlo", scenario("experiment_1khz"), "--runs", "2000"],
                     ["sweep", scenario("experiment_1khz"), "--key", "controller.k4", "--values", "1:2:50"]):
            r = self.ehs(*args, "--no-plots", "--out", "", timeout=20)
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn("--out '': is empty", r.stderr)
            self.assertEqual(r.stdout, "", args)  # no draw or run was made

    # Outputs: only regular files; a device, FIFO or socket is refused by name and left as it was.
    def special_targets(self):
        fifo = self.path("fifo")
        os.mkfifo(fifo)
        sock_path = self.path("sock")
        sock = socket.socket(socket.AF_UNIX)
        sock.bind(sock_path)
        self.addCleanup(sock.close)
        targets = [(fifo, "a FIFO (named pipe)", stat.S_ISFIFO), (sock_path, "a socket", stat.S_ISSOCK),
                   (self.tmp, "a directory", stat.S_ISDIR)]
        if os.geteuid() == 0:  # mknod needs root (and a container that allows it)
            dev = self.path("null")
            try:
                os.mknod(dev, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
                targets.append((dev, "a character device", stat.S_ISCHR))
            except OSError:
                pass
        if os.path.exists("/dev/full"):  # a full device: the reproducer exited 0 writing to it
            targets.append(("/dev/full", "a character device", stat.S_ISCHR))
        return targets

    def test_special_files_are_refused_as_outputs(self):
        for target, what, is_kind in self.special_targets():
            for args in (["tune", "--wn", "387", "--zeta", "1.03", "--json", target],
                         ["check", scenario("experiment_1khz"), "--json", target],
                         ["export", scenario("experiment_1khz"), "--format", "c", "--out", target]):
                r = self.ehs(*args)
                self.assertEqual(r.returncode, 2, f"{args}: {r.stderr}")
                self.assertIn(f"{target}: is {what}, not a regular file", r.stderr, args)
                self.assertEqual(r.stdout, "", args)  # refused before any work
                self.assertTrue(is_kind(os.lstat(target).st_mode), args)

    def test_json_targets_are_checked_before_the_work(self):
        for bad, part in ((self.path("no/such/dir/t.json"), "does not exist"), ("", "is empty")):
            for args in (["tune", "--wn", "387", "--zeta", "1.03", "--json", bad],
                         ["check", scenario("experiment_1khz"), "--worst-case", "--json", bad]):
                r = self.ehs(*args)
                self.assertEqual(r.returncode, 2, f"{args}: {r.stderr}")
                self.assertIn(part, r.stderr)
                self.assertEqual(r.stdout, "", args)

    # Options out of range exit 2 naming the option; JSON never holds inf/nan tokens.
    def test_tune_options_are_not_replaced_silently(self):
        for opt, value in (("--sample-time", "0"), ("--kappa", "0"), ("--sample-time", "nan"), ("--kappa", "-1")):
            r = self.ehs("tune", "--wn", "387", "--zeta", "1.03", opt, value)
            self.assertEqual(r.returncode, 2, f"{opt} {value}: {r.stderr}{r.stdout}")
            self.assertIn(opt, r.stderr)

    def test_tune_json_is_strict_json(self):
        js = self.path("t.json")
        r = self.ehs("tune", "--wn", "387", "--zeta", "1.03", "--kappa", "inf", "--json", js)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(strict_json(js)["kappa"], "inf")
        r = self.ehs("tune", "--wn", "1e308", "--zeta", "1.03", "--json", self.path("big.json"))
        self.assertEqual(r.returncode, 2, r.stderr + r.stdout)
        self.assertIn("not finite", r.stderr)
        self.assertNotIn("inf", r.stdout)
        self.assertFalse(os.path.exists(self.path("big.json")))

    def test_export_name_must_compile(self):
        for name in ("int", "struct", "class", "_Bool", "__x", "ehs_rt_step"):
            r = self.ehs("export", scenario("experiment_1khz"), "--format", "c", "--name", name)
            self.assertEqual(r.returncode, 2, f"{name}: {r.stderr}")
            self.assertIn(f"--name {name}:", r.stderr)
        cc = shutil.which("cc")
        if cc:  # an ordinary name still gives a header that compiles
            h = self.path("plc_axis.h")
            self.assertEqual(self.ehs("export", scenario("experiment_1khz"), "--format", "c", "--name", "plc_axis",
                                      "--out", h).returncode, 0)
            src = self.path("use.c")
            with open(src, "w") as f:
                f.write('#include "plc_axis.h"\nint main(void) { return 0; }\n')
            r = subprocess.run([cc, "-std=c99", "-fsyntax-only", "-I", self.tmp, "-I", os.path.join(SRC, "include"), src],
                               capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)

    # Option ranges and the wall-time budget of ehs check.
    def test_check_options_out_of_range_are_refused(self):
        for args, part in ((["--worst-case", "--random-points", "18446744073709551615"], "--random-points"),
                           (["--worst-case", "--random-points", "-1"], "--random-points"),
                           (["--window", "0"], "--window"), (["--window", "1001"], "--window")):
            r = self.ehs("check", scenario("experiment_1khz"), *args, timeout=30)
            self.assertEqual(r.returncode, 2, f"{args}: {r.stderr}")
            self.assertIn(part, r.stderr)

    def test_check_stops_on_the_wall_time_budget(self):
        for args in (["--window", "1000"], ["--worst-case", "--random-points", "100000"]):
            r = self.ehs("check", scenario("experiment_1khz"), "--set", "sim.max_wall_time_s=0.5", *args, timeout=60)
            self.assertEqual(r.returncode, 3, f"{args}: {r.stderr}")
            self.assertIn("wall-time budget spent", r.stderr)
            self.assertIn("sim.max_wall_time_s = 0.5 s", r.stderr)

    def test_seed_out_of_range_is_refused(self):
        for seed in ("-1", "18446744073709551616", "1e23", "1.5", ""):
            for cmd in (["montecarlo", scenario("experiment_1khz"), "--runs", "1", "--no-plots", "--out",
                         self.path("mc")], ["check", scenario("experiment_1khz"), "--worst-case"]):
                r = self.ehs(*cmd, "--seed", seed, timeout=30)
                self.assertEqual(r.returncode, 2, f"{cmd[0]} --seed {seed}: {r.stderr}")
                self.assertIn("--seed", r.stderr)
        r = self.ehs("montecarlo", scenario("experiment_1khz"), "--set", "sim.duration_s=0.2", "--runs", "1",
                     "--seed", "18446744073709551615", "--no-plots", "--out", self.path("mc"))
        self.assertEqual(r.returncode, 0, r.stderr)

    def test_duration_that_is_not_a_whole_number_of_samples(self):
        r = self.ehs("run", scenario("experiment_1khz"), "--set", "axis.sample_time_s=0.0007", "--set",
                     "sim.output_interval_s=0.0007", "--out", self.path("run"))
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("sim.duration_s: in sim.mode = \"sampled\" it must be a whole multiple of axis.sample_time_s "
                      "(got 4 / 7e-04 = 5714.28", r.stderr)
        self.assertFalse(os.path.exists(self.path("run")))

    def test_every_json_written_is_strict_json(self):
        # run, compare (with a controller that stops), check --json (worst case), montecarlo,
        # sweep and replay: no inf/nan token anywhere (docs/outputs.md).
        short = ["--set", "sim.duration_s=0.2"]
        cases = [["run", scenario("experiment_1khz"), *short, "--out", self.path("j_run")],
                 ["run", scenario("experiment_1khz"), *short, "--set", "controller.kappa=inf", "--out",
                  self.path("j_run_inf")],
                 ["compare", scenario("table2"), *STOPS, "--controllers", "proposed,pid", "--no-plots", "--out",
                  self.path("j_cmp")],
                 ["check", scenario("experiment_1khz"), "--set", "observer.bandwidth_rad_s=700", "--worst-case",
                  "--random-points", "2", "--json", self.path("j_check.json")],
                 ["montecarlo", scenario("experiment_1khz"), *short, "--runs", "2", "--no-plots", "--out",
                  self.path("j_mc")],
                 ["sweep", scenario("experiment_1khz"), *short, "--key", "controller.k4", "--values", "0,1",
                  "--no-plots", "--out", self.path("j_sw")]]
        for args in cases:
            r = self.ehs(*args)
            self.assertIn(r.returncode, (0, 3, 5), f"{args}: {r.stderr}")
        found = list(json_files(self.tmp))
        self.assertGreaterEqual(len(found), 8, found)
        for p in found:
            strict_json(p)

    def test_sweep_records_and_warns_of_a_failed_check(self):
        out = self.path("sw_check")
        r = self.ehs("sweep", scenario("experiment_1khz"), "--key", "observer.bandwidth_rad_s", "--values",
                     "700,2500", "--no-plots", "--out", out)  # 2500: the shipped (stable) design
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("the pre-flight check finds 1 of the 2 designs not stable", r.stderr)
        import csv
        with open(os.path.join(out, "sweep.csv")) as f:
            verdicts = [row["check_verdict"] for row in csv.DictReader(f)]
        self.assertEqual(verdicts[0], "unstable")


if __name__ == "__main__":
    EHS, SRC = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0], "-v"])
