"""pytest fixtures for the Python module (scripts/test runs this suite after ctest).

The module is imported from $RPN_BINARY_DIR/python (default: build/ beside tests/). Trained
checkpoints are made once per session with the rpn binary on tiny doorkey-d2 data (one epoch)."""

import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("RPN_BINARY_DIR", ROOT / "build"))
sys.path.insert(0, str(BUILD / "python"))
os.environ.setdefault("OMP_NUM_THREADS", "1")

import rpn  # noqa: E402


def run_rpn(*args, check=True, cwd=None):
    """Runs build/rpn; returns the CompletedProcess (text)."""
    r = subprocess.run([str(BUILD / "rpn"), *map(str, args)], capture_output=True, text=True,
                       cwd=cwd)
    if check and r.returncode != 0:
        raise AssertionError(f"rpn {' '.join(map(str, args))}: exit {r.returncode}: {r.stderr}")
    return r


@pytest.fixture(scope="session")
def rpn_cli():
    return run_rpn


@pytest.fixture(scope="session")
def workdir(tmp_path_factory):
    return tmp_path_factory.mktemp("rpn")


@pytest.fixture(scope="session")
def grid_data(workdir):
    """A doorkey-d2 training set (20 demos) and a disjoint validation set (5 demos)."""
    data, val = workdir / "d.h5", workdir / "v.h5"
    run_rpn("generate", "--task", "doorkey-d2", "--demos", 20, "--seed", 0, "--out", data,
            "--quiet")
    run_rpn("generate", "--task", "doorkey-d2", "--demos", 5, "--seed", 1000000, "--out", val,
            "--quiet")
    return data, val


def _train(workdir, data, val, kind, name):
    run = workdir / name
    if not (run / "best.pt").exists():
        run_rpn("train", "--model", kind, "--data", data, "--val", val, "--out", run, "--epochs",
                1, "--quiet")
    return run / "best.pt"


@pytest.fixture(scope="session")
def grid_checkpoints(workdir, grid_data):
    """{kind: best.pt} for rpn, ss-only, rp-only, e2e trained one epoch on doorkey-d2."""
    data, val = grid_data
    return {k: _train(workdir, data, val, k, "grid-" + k) for k in ("rpn", "ss-only", "rp-only",
                                                                   "e2e")}


@pytest.fixture(scope="session")
def kitchen_checkpoint(workdir):
    """An RPN trained one epoch on 3 kitchen-i1-d1 demos (teleport generation)."""
    if not rpn._core.with_kitchen:
        pytest.skip("built without Kitchen 3D (RPN_WITH_BULLET=OFF)")
    data, val = workdir / "k.h5", workdir / "kv.h5"
    if not data.exists():
        run_rpn("generate", "--task", "kitchen-i1-d1", "--demos", 3, "--seed", 0, "--out", data,
                "--teleport", "--quiet")
        run_rpn("generate", "--task", "kitchen-i1-d1", "--demos", 2, "--seed", 1000000, "--out",
                val, "--teleport", "--quiet")
    return _train(workdir, data, val, "rpn", "kitchen-rpn")
