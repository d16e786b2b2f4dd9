"""Shared fixtures of the Python module's tests: the CLI beside the module, and small bakes."""

import json
import os
import subprocess
from pathlib import Path

import pytest

SOURCE = Path(os.environ["OVERCAST_SOURCE_DIR"])
CLI = os.environ["OVERCAST_BIN"]
SAMPLE = SOURCE / "samples" / "box_on_ground.gltf"
# Small and quick, but every phase runs (probes, occlusion, vertices, mesh tests).
QUICK = {"rays": 64, "occlusion_rays": 64, "threads": 2}


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """A skip is a failure here (tools/test.sh: a skip is never read as a pass)."""
    outcome = yield
    report = outcome.get_result()
    if report.skipped:
        report.outcome = "failed"
        report.longrepr = f"skipped, which counts as a failure: {report.longrepr}"


def run_cli(*args, check=True):
    """Runs the overcast CLI; returns (exit code, stdout, stderr)."""
    p = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"overcast {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
    return p.returncode, p.stdout, p.stderr


def cli_json(*args):
    return json.loads(run_cli(*args, "--json")[1])


@pytest.fixture(scope="session")
def baked(tmp_path_factory):
    """The sample scene baked by the CLI with QUICK settings."""
    out = tmp_path_factory.mktemp("baked") / "cli.ovc"
    run_cli("bake", SAMPLE, "-o", out, "--rays", QUICK["rays"], "--occlusion-rays", QUICK["occlusion_rays"],
            "--threads", QUICK["threads"])
    return out
