"""The installed package: `cmake --install <build> --component python` puts bipedlqr where the
interpreter of that prefix looks, and it imports and runs from there alone."""

import os
import pathlib
import subprocess
import sys

import bipedlqr


def test_the_installed_package_imports_from_its_prefix(tmp_path):
    build = pathlib.Path(bipedlqr.__file__).resolve().parents[2]
    done = subprocess.run(["cmake", "--install", str(build), "--prefix", str(tmp_path), "--component", "python"],
                          capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    found = sorted(tmp_path.glob("lib/python3*/*-packages/bipedlqr/__init__.py"))
    assert len(found) == 1, list(tmp_path.rglob("*"))
    site = found[0].parents[1]
    # dist-packages where this interpreter's own packages are (Debian), else site-packages.
    assert site.parent.name == f"python{sys.version_info.major}.{sys.version_info.minor}"
    assert any(p.endswith(site.name) for p in sys.path)
    environment = dict(os.environ, PYTHONPATH=str(site))
    script = ("import bipedlqr; print(bipedlqr.__file__); r = bipedlqr.simulate(ssp=0.2, step=0.1); "
              "print(r.completed, r.pi is not None)")
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=environment,
                         cwd=tmp_path, check=False)
    assert run.returncode == 0, run.stderr
    path, outcome = run.stdout.splitlines()
    assert pathlib.Path(path).resolve().is_relative_to(tmp_path.resolve())
    assert outcome == "True True"
