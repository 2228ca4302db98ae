# SPDX-License-Identifier: BSD-3-Clause
"""End-to-end tests of what `ehs` writes: a run's directory published as a whole, killed or failed
publication at every step, concurrent runs into one --out, the --out and scenario FILE rules, the
trace.columns.json sidecar and metrics streamed as the run goes.

usage: cli_outputs_test.py EHS SOURCE_DIR
"""
import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import unittest

EHS = SRC = None
# Publication steps of EHS_TEST_FAIL_AT / EHS_TEST_KILL_AT, in order (ehs/results/publication.hpp).
RUN_STEPS = ["staged", "written", "locked", "swapped", "done"]


def ehs(*args, env=None, timeout=120):
    e = dict(os.environ)
    e.update(env or {})
    return subprocess.run([EHS, *args], capture_output=True, text=True, timeout=timeout, env=e)


def scenario(name):
    return os.path.join(SRC, "scenarios", "paper", name + ".toml")


def fig1(duration):
    """fig1 shortened: a result whose duration tells which run wrote it."""
    return [scenario("fig1_sine"), "--set", f"sim.duration_s={duration}", "--set", "sim.output_interval_s=0.01"]


class Outputs(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="ehs-outputs-")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def out(self, name):
        return os.path.join(self.tmp, name)

    def leftovers(self):
        return sorted(n for n in os.listdir(self.tmp) if ".staging-" in n or ".old-" in n)

    def result_of(self, d):
        """The duration of the complete result in d, or a failure if d is not one complete result."""
        names = sorted(os.listdir(d))
        self.assertEqual(names, ["metrics.json", "scenario.toml", "trace.columns.json", "trace.csv"], d)
        with open(os.path.join(d, "metrics.json")) as f:
            m = json.load(f)
        with open(os.path.join(d, "trace.csv")) as f:
            rows = list(csv.reader(f))
        with open(os.path.join(d, "scenario.toml")) as f:
            toml = f.read()
        duration = m["duration_s"]
        # One run's files: trace rows, metrics and resolved scenario all say the same duration.
        self.assertEqual(len(rows) - 1, round(duration / 0.01) + 1, d)
        self.assertAlmostEqual(float(rows[-1][0]), duration, places=9)
        self.assertIn(f"duration_s = {duration}", toml)
        return duration

    def test_kill_at_every_step_leaves_old_or_new_and_next_run_cleans(self):
        d = self.out("res")
        r = ehs("run", *fig1(0.2), "--out", d)
        self.assertEqual(r.returncode, 0, r.stderr)
        for i, step in enumerate(RUN_STEPS):
            old = self.result_of(d)
            new = 0.3 if old != 0.3 else 0.2
            r = ehs("run", *fig1(new), "--out", d, env={"EHS_TEST_KILL_AT": step})
            self.assertEqual(r.returncode, -signal.SIGKILL, (step, r.stderr))
            got = self.result_of(d)  # never a mix
            self.assertEqual(got, old if RUN_STEPS.index(step) < RUN_STEPS.index("swapped") else new, step)
            # The next run into the same parent removes the killed run's staging directory.
            other = self.out(f"other{i}")
            self.assertEqual(ehs("run", *fig1(0.1), "--out", other).returncode, 0)
            self.assertEqual(self.leftovers(), [], step)
            self.result_of(d)

    def test_two_rename_fallback_killed_or_failed_at_every_step(self):
        # As on a file system without renameat2(RENAME_EXCHANGE): DIR renamed aside, then staging in.
        d = self.out("res")
        self.assertEqual(ehs("run", *fig1(0.2), "--out", d).returncode, 0)
        steps = ["staged", "written", "locked", "aside", "swapped", "done"]
        for step in steps:
            old = self.result_of(d)
            new = 0.3 if old != 0.3 else 0.2
            env = {"EHS_TEST_NO_EXCHANGE": "1", "EHS_TEST_KILL_AT": step}
            r = ehs("run", *fig1(new), "--out", d, env=env)
            self.assertEqual(r.returncode, -signal.SIGKILL, (step, r.stderr))
            if step == "aside":
                self.assertFalse(os.path.exists(d))  # the window this path has; the next run repairs it
            # The next run into the same DIR puts a moved-aside DIR back before anything else.
            self.assertEqual(ehs("run", *fig1(0.1), "--out", self.out("other"), env={"EHS_TEST_NO_EXCHANGE": "1"}).returncode, 0)
            if step == "aside":
                self.assertTrue(os.path.exists(os.path.join(self.tmp, f".res.old-{self.leftover_pid()}")))
                r = ehs("run", *fig1(new), "--out", d, env={"EHS_TEST_FAIL_AT": "staged"})  # repairs, then fails
                self.assertEqual(r.returncode, 1)
                self.assertEqual(self.result_of(d), old)
                continue
            self.assertEqual(self.leftovers(), [], step)
            self.assertEqual(self.result_of(d), old if steps.index(step) < steps.index("swapped") else new, step)
        for step in ("aside",):
            for sig in (signal.SIGTERM, signal.SIGINT):
                old = self.result_of(d)
                env = {"EHS_TEST_NO_EXCHANGE": "1", "EHS_TEST_KILL_AT": step, "EHS_TEST_SIGNAL": str(int(sig))}
                r = ehs("run", *fig1(0.3 if old != 0.3 else 0.2), "--out", d, env=env)
                self.assertEqual(r.returncode, -sig)
                self.assertEqual(self.result_of(d), old)  # the handler put DIR back
                self.assertEqual(self.leftovers(), [])

    def leftover_pid(self):
        (name,) = self.leftovers()
        return name.rsplit("-", 1)[1]

    def test_sigterm_and_sigint_remove_the_staging_directory(self):
        d = self.out("res")
        self.assertEqual(ehs("run", *fig1(0.2), "--out", d).returncode, 0)
        for sig in (signal.SIGTERM, signal.SIGINT):
            for step in ("staged", "written", "locked", "swapped"):
                r = ehs("run", *fig1(0.3), "--out", d, env={"EHS_TEST_KILL_AT": step, "EHS_TEST_SIGNAL": str(int(sig))})
                self.assertEqual(r.returncode, -sig, (sig, step, r.stderr))
                self.assertEqual(self.leftovers(), [], (sig, step))  # removed by the handler, no next run needed
                self.assertIn(self.result_of(d), (0.2, 0.3))
                self.assertEqual(ehs("run", *fig1(0.2), "--out", d).returncode, 0)

    def test_failure_at_every_step_leaves_the_old_result(self):
        d = self.out("res")
        self.assertEqual(ehs("run", *fig1(0.2), "--out", d).returncode, 0)
        for step in ("staged", "written", "locked"):
            r = ehs("run", *fig1(0.3), "--out", d, env={"EHS_TEST_FAIL_AT": step})
            self.assertEqual(r.returncode, 1, (step, r.stderr))
            self.assertIn(f"injected failure at publication step '{step}'", r.stderr)
            self.assertEqual(self.result_of(d), 0.2, step)
            self.assertEqual(self.leftovers(), [], step)

    def test_compare_killed_at_every_step(self):
        d = self.out("cmp")
        base = [scenario("table2"), "--set", "sim.duration_s=0.2", "--controllers", "proposed,pid", "--no-plots"]
        self.assertEqual(ehs("compare", *base, "--out", d).returncode, 0)
        for step in ("staged", "written", "locked", "swapped"):
            r = ehs("compare", *base, "--out", d, env={"EHS_TEST_KILL_AT": step})
            self.assertEqual(r.returncode, -signal.SIGKILL, step)
            for c in ("proposed", "pid"):
                self.assertEqual(sorted(os.listdir(os.path.join(d, c))),
                                 ["metrics.json", "scenario.toml", "trace.columns.json", "trace.csv"])
            self.assertTrue(os.path.exists(os.path.join(d, "comparison.json")))
            self.assertEqual(ehs("compare", *base, "--out", d).returncode, 0)
            self.assertEqual(self.leftovers(), [], step)

    def test_concurrent_runs_never_mix_files(self):
        d = self.out("res")
        self.assertEqual(ehs("run", *fig1(0.2), "--out", d).returncode, 0)
        stop = threading.Event()
        seen, problems = [], []

        def watch():
            # A reader that opens DIR once sees the files of one run only (the swap is one rename;
            # the directory it opened may lose files afterwards, when the old result is removed).
            while not stop.is_set():
                try:
                    fd = os.open(d, os.O_RDONLY | os.O_DIRECTORY)
                except FileNotFoundError as e:
                    problems.append(repr(e))  # DIR is never absent
                    continue
                try:
                    durations = set()
                    for name in os.listdir(fd):
                        try:
                            with open(name, opener=lambda p, fl: os.open(p, fl, dir_fd=fd)) as f:
                                text = f.read()
                        except FileNotFoundError:
                            continue
                        if name == "metrics.json" and text:
                            durations.add(json.loads(text)["duration_s"])
                        elif name == "scenario.toml" and text:
                            durations.add(float(text.split("duration_s = ")[1].split()[0]))
                        elif name == "trace.csv" and text.endswith("\n"):
                            durations.add(round((len(text.splitlines()) - 2) * 0.01, 9))
                    if len(durations) > 1:
                        problems.append(f"mixed: {durations}")
                    seen.append(len(durations))
                finally:
                    os.close(fd)

        w = threading.Thread(target=watch)
        w.start()
        try:
            for i in range(12):
                procs = [subprocess.Popen([EHS, "run", *fig1(dur), "--out", d], stdout=subprocess.DEVNULL,
                                          stderr=subprocess.PIPE, text=True) for dur in (0.2, 0.3)]
                for p in procs:
                    _, err = p.communicate(timeout=120)
                    self.assertEqual(p.returncode, 0, err)
                self.assertIn(self.result_of(d), (0.2, 0.3))
        finally:
            stop.set()
            w.join()
        self.assertEqual(problems, [])
        self.assertGreater(len(seen), 0)
        self.assertEqual(self.leftovers(), [])

    def test_out_rules(self):
        f = self.out("existing-file.txt")
        with open(f, "w") as fh:
            fh.write("keep me\n")
        dangling = self.out("dangling")
        os.symlink(self.out("nowhere"), dangling)
        mine = self.out("mine")
        os.makedirs(mine)
        with open(os.path.join(mine, "notes.txt"), "w") as fh:
            fh.write("mine\n")
        cases = [(f, "exists and is not a directory"), (os.path.join(f, "sub"), "would be below a file"),
                 ("", "is empty"), (dangling, "dangling"), (mine, "neither empty nor an ehs result")]
        for out, needle in cases:
            for cmd in (["run", *fig1(0.1)], ["compare", scenario("table2"), "--set", "sim.duration_s=0.1",
                                              "--controllers", "pid", "--no-plots"]):
                r = ehs(*cmd, "--out", out)
                self.assertEqual(r.returncode, 2, (cmd[0], out, r.stderr))
                self.assertIn("--out", r.stderr)
                self.assertIn(needle, r.stderr, (cmd[0], out))
                self.assertIn("--out must name a directory", r.stderr)
        with open(f) as fh:
            self.assertEqual(fh.read(), "keep me\n")  # ehs compare --out existing-file.txt keeps the file
        with open(os.path.join(mine, "notes.txt")) as fh:
            self.assertEqual(fh.read(), "mine\n")
        self.assertFalse(os.path.lexists(self.out("nowhere")))
        self.assertEqual(self.leftovers(), [])
        # A symbolic link to a results directory: published where it points, the link stays.
        target = self.out("target")
        self.assertEqual(ehs("run", *fig1(0.1), "--out", target).returncode, 0)
        link = self.out("link")
        os.symlink(target, link)
        self.assertEqual(ehs("run", *fig1(0.2), "--out", link).returncode, 0)
        self.assertTrue(os.path.islink(link))
        self.assertEqual(self.result_of(target), 0.2)

    def test_scenario_file_rules(self):
        d = self.out("res")
        big = self.out("big.toml")
        with open(big, "w") as fh:
            fh.write("#" * (1 << 20) + "\n")
        fifo = self.out("fifo.toml")
        os.mkfifo(fifo)
        cases = [(self.tmp, "is a directory"), ("/dev/zero", "is a character device"), (big, "has 1048577 bytes"),
                 (fifo, "is a FIFO")]
        for path, needle in cases:
            r = ehs("run", path, "--out", d, timeout=20)
            self.assertEqual(r.returncode, 2, (path, r.stderr))
            self.assertIn(path + ": " + needle, r.stderr)
            self.assertIn("a scenario file must be a regular file of at most 1048576 bytes", r.stderr)
        self.assertFalse(os.path.exists(d))

    def test_nothing_is_written_outside_out(self):
        # A scenario named ".." would put its run directory in the parent of --out: refused (the
        # name must be a plain file name; publication would refuse it too), the parent untouched,
        # --out not created.
        scen = self.out("scen")
        os.makedirs(scen)
        with open(os.path.join(scen, "up.toml"), "w") as f:
            f.write('[scenario]\nname = ".."\n[sim]\nduration_s = 0.05\n')
        parent = self.out("parent")
        os.makedirs(parent)
        before = sorted(os.listdir(parent))
        r = ehs("reproduce", "--scenarios", scen, "--no-plots", "--out", os.path.join(parent, "results"))
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("scenario.name: must be a plain file name", r.stderr)
        self.assertEqual(sorted(n for n in os.listdir(parent) if not n.endswith(".lock")), before)
        self.assertEqual(sorted(os.listdir(self.tmp)), ["parent", "scen"])

    def test_trace_columns_sidecar_gives_every_column_a_unit(self):
        d = self.out("res")
        self.assertEqual(ehs("run", *fig1(0.1), "--out", d).returncode, 0)
        with open(os.path.join(d, "trace.columns.json")) as f:
            side = json.load(f)
        self.assertEqual(side["file"], "trace.csv")
        units = {c["name"]: c["unit"] for c in side["columns"]}
        with open(os.path.join(d, "trace.csv")) as f:
            header = f.readline().strip().split(",")
        self.assertEqual([c["name"] for c in side["columns"]], header)
        self.assertEqual((units["t"], units["x1"], units["x3"], units["u"], units["k_d"]), ("s", "m", "Pa", "mA", "rad/s"))
        try:
            import pandas
        except ImportError:
            return
        df = pandas.read_csv(os.path.join(d, "trace.csv"))
        self.assertEqual(list(df.columns), header)
        self.assertEqual(len(df), 11)

    def test_decimated_sampled_run_has_the_metrics_of_every_sample(self):
        every, decimated = self.out("every"), self.out("decimated")
        base = [scenario("experiment_1khz"), "--set", "sim.duration_s=1"]
        self.assertEqual(ehs("run", *base, "--out", every).returncode, 0)
        self.assertEqual(ehs("run", *base, "--set", "sim.output_interval_s=0.05", "--out", decimated).returncode, 0)
        with open(os.path.join(every, "metrics.json")) as f:
            a = json.load(f)
        with open(os.path.join(decimated, "metrics.json")) as f:
            b = json.load(f)
        for k in ("peak_error_m", "steady_peak_error_m", "rms_error_m", "steady_rms_error_m", "max_abs_current_mA",
                  "current_total_variation_mA", "duration_s"):
            self.assertEqual(a[k], b[k], k)
        with open(os.path.join(every, "trace.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 1001)
        e = [abs(float(r["x1"]) - float(r["x1d"])) for r in rows]
        self.assertAlmostEqual(max(e), a["peak_error_m"], delta=1e-9 * max(e) + 1e-15)  # 10 digits in the CSV
        with open(os.path.join(decimated, "trace.csv")) as f:
            self.assertEqual(len(f.readlines()), 1 + 21)


if __name__ == "__main__":
    EHS, SRC = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0], "-v"])
