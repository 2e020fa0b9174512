"""Fixtures of the Python module's tests: the module from the build tree (PYTHONPATH=build/python,
as scripts/test.sh sets it), the command line beside it and the repository's test data."""

import json
import os
import pathlib
import subprocess
import threading

import pytest

import bipedlqr

REPOSITORY = pathlib.Path(__file__).resolve().parents[2]


def _cli_path():
    if os.environ.get("BIPEDLQR_CLI"):
        return pathlib.Path(os.environ["BIPEDLQR_CLI"])
    # build/python/bipedlqr/__init__.py -> build/cli/bipedlqr
    return pathlib.Path(bipedlqr.__file__).resolve().parents[2] / "cli" / "bipedlqr"


@pytest.fixture(scope="session")
def cli():
    """Runs `bipedlqr <args> --json` and returns the parsed JSON."""
    path = _cli_path()
    if not path.exists():
        pytest.fail(f"the command line is not built at {path} (set BIPEDLQR_CLI)")

    def run(*args):
        done = subprocess.run([str(path), *args, "--json"], capture_output=True, text=True, check=False)
        assert done.returncode == 0, done.stderr
        return json.loads(done.stdout)

    return run


@pytest.fixture(scope="session")
def carex_cases():
    folder = REPOSITORY / "tests" / "data" / "carex"
    index = json.loads((folder / "index.json").read_text())
    return [json.loads((folder / case["file"]).read_text()) for case in index["cases"]]


def assert_json_close(python, cli, path="", rtol=1e-12, skip=("wall_time_s",)):
    """Every number of two JSON documents equal to rtol (relative, absolute near 0), every other
    value equal, the same keys."""
    if isinstance(cli, dict):
        assert isinstance(python, dict), path
        assert set(python) == set(cli), f"{path}: keys {sorted(set(python) ^ set(cli))}"
        for key in cli:
            if key not in skip:
                assert_json_close(python[key], cli[key], f"{path}.{key}", rtol, skip)
    elif isinstance(cli, list):
        assert isinstance(python, list) and len(python) == len(cli), path
        for i, (p, c) in enumerate(zip(python, cli)):
            assert_json_close(p, c, f"{path}[{i}]", rtol, skip)
    elif isinstance(cli, float) or (isinstance(cli, int) and not isinstance(cli, bool)):
        assert isinstance(python, (int, float)) and not isinstance(python, bool), path
        assert abs(python - cli) <= rtol * max(1.0, abs(cli)), f"{path}: {python} vs {cli}"
    else:
        assert python == cli, f"{path}: {python!r} vs {cli!r}"


def in_threads(function, arguments):
    """function(argument) for every argument, each on a thread of its own, all at once: the
    results in the arguments' order."""
    results = [None] * len(arguments)

    def worker(i):
        results[i] = function(arguments[i])

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(len(arguments))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return results
