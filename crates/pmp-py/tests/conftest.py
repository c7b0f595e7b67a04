"""Shared fixtures: the repository's paths and the `pmp` command line, the independent
reference the bindings are checked against (same Rust code, reached through another door)."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def pmp_cli() -> str:
    """The `pmp` binary: $PMP_CLI, else built here as `cargo test --workspace` builds it (the
    workspace's features, the test profile), so that after it the build is a no-op, and the
    binary is never stale."""
    path = os.environ.get("PMP_CLI")
    if path:
        return path
    subprocess.run(["cargo", "build", "-q", "--workspace", "--bin", "pmp", "--profile", "test"], cwd=ROOT, check=True)
    return str(ROOT / "target" / "debug" / "pmp")


@pytest.fixture(scope="session")
def panda():
    import pmp

    return pmp.Robot.from_urdf(ROOT / "robots" / "panda.urdf").chain("panda_link8")


@pytest.fixture(scope="session")
def paper_arm():
    import pmp

    return pmp.Robot.paper_arm().chain("hand_tip")
