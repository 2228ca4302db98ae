#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""`import ehs` after `cmake --install` with no PYTHONPATH (docs/python.md, "Installing").

usage: python_install_test.py PREFIX PYDIR VERSION
  PREFIX: a fresh install of this build; PYDIR: EHS_PYTHON_INSTALL_DIR (relative to PREFIX).

The package is installed into the interpreter's own package directory under the prefix. To show
that /usr/bin/python3 then finds it by itself, the install is seen as /usr/local (where Debian's
python3 looks) in a private mount namespace (`unshare -m`, the prefix bind-mounted over
/usr/local; nothing outside the namespace changes), and in a fresh environment (no PYTHONPATH, an
empty working directory): `import ehs; print(ehs.__version__, ehs.data_path())`, the design tools,
and the shipped notebook executed from share/ehs/examples in an empty directory. Exit 77 (skipped)
where a mount namespace cannot be made (not root) or the interpreter does not search
/usr/local/PYDIR. Outside the namespace: the installed plotting script finds the package under
the prefix by itself.
"""
import os
import shlex
import shutil
import subprocess
import sys
import tempfile

SKIP = 77


def fresh_env():
    return {"PATH": "/usr/bin:/bin", "HOME": tempfile.gettempdir(), "MPLBACKEND": "Agg", "LANG": "C.UTF-8",
            "PYDEVD_DISABLE_FILE_VALIDATION": "1"}


def main(prefix, pydir, version):
    pkg = os.path.join(prefix, pydir, "ehs")
    for f in ("__init__.py", "_version.py", "_paths.py", os.path.join("plot", "__init__.py")):
        assert os.path.isfile(os.path.join(pkg, f)), f"not installed: {pkg}/{f}"
    assert any(n.startswith("_core.") and n.endswith(".so") for n in os.listdir(pkg)), f"no _core*.so in {pkg}"
    # (A prefix reused from before may still hold the former share/ehs/python: the import below
    # checks where ehs comes from instead.)

    # The installed plotting script finds the package under its own prefix (ehs reproduce runs it).
    script = os.path.join(prefix, "share", "ehs", "scripts", "plot_results.py")
    r = subprocess.run(["/usr/bin/python3", script], capture_output=True, text=True, env=fresh_env(),
                       cwd=tempfile.gettempdir())
    assert r.returncode == 2 and "required: DIR" in r.stderr and "Error" not in r.stderr.replace("error:", ""), r.stderr

    local = "/usr/local/" + pydir
    r = subprocess.run(["/usr/bin/python3", "-c", f"import sys; print({local!r} in sys.path)"],
                       capture_output=True, text=True, env=fresh_env())
    if r.stdout.strip() != "True":
        print(f"skipped: /usr/bin/python3 does not search {local}")
        return SKIP
    probe = subprocess.run(["unshare", "-m", "--propagation", "private", "true"], capture_output=True, text=True)
    if probe.returncode != 0:
        print(f"skipped: no private mount namespace here ({probe.stderr.strip()})")
        return SKIP

    with tempfile.TemporaryDirectory() as empty, tempfile.TemporaryDirectory() as nbdir:
        shutil.copy(os.path.join(prefix, "share", "ehs", "examples", "python", "tour.ipynb"), nbdir)
        checks = [
            # Exactly the command of the docs, in a fresh shell.
            '/usr/bin/python3 -c "import ehs; print(ehs.__version__, ehs.data_path())"',
            "/usr/bin/python3 -c " + shlex.quote(
                "import ehs, ehs._core; p = '/usr/local/" + pydir + "/ehs/'; "
                "assert ehs.__file__.startswith(p) and ehs._core.__file__.startswith(p), (ehs.__file__, ehs._core.__file__); "
                "df, s = ehs.montecarlo(ehs.data_path('paper', 'experiment_1khz_fast.toml'), runs=4, seed=1, threads=2); "
                "sw = ehs.sweep(ehs.data_path('paper', 'fig1_sine.toml'), 'controller.k4', [0, 1]); "
                "assert len(df) == 4 and s['outcomes']['ok'] == 4 and list(sw['outcome']) == ['ok', 'ok']; "
                "print('installed ehs ok')"),
            f"cd {shlex.quote(nbdir)} && /usr/bin/jupyter nbconvert --to notebook --execute tour.ipynb "
            "--output executed.ipynb && echo 'notebook ok'",
        ]
        inner = (f"mount --bind {shlex.quote(prefix)} /usr/local && cd {shlex.quote(empty)} && "
                 + " && ".join(checks))
        r = subprocess.run(["unshare", "-m", "--propagation", "private", "sh", "-c", inner],
                           capture_output=True, text=True, env=fresh_env())
        print(r.stdout)
        assert r.returncode == 0, f"failed ({r.returncode}):\n{r.stdout}\n{r.stderr}"
        first = r.stdout.splitlines()[0].split()
        assert first == [version, "/usr/local/share/ehs/scenarios"], first
        assert "installed ehs ok" in r.stdout and "notebook ok" in r.stdout, r.stdout
        assert os.listdir(empty) == [], os.listdir(empty)
    print("import ehs from the installed prefix: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
