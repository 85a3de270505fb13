"""Fixtures shared by the core tests."""

import os
import subprocess

import pytest
from folders import SAMPLES


@pytest.fixture
def read_only_dir(tmp_path):
    """A directory nobody can write to, root included (CI runs as root), holding one file."""
    folder = tmp_path / "locked"
    folder.mkdir()
    (folder / "result.c3d").write_bytes(b"keep me")
    if os.geteuid() == 0:
        if subprocess.run(["chattr", "+i", str(folder)], capture_output=True).returncode:
            pytest.skip("cannot make a directory read-only for root here (chattr +i failed)")
    else:
        folder.chmod(0o555)
    yield folder
    if os.geteuid() == 0:
        subprocess.run(["chattr", "-i", str(folder)], capture_output=True)
    folder.chmod(0o755)


@pytest.fixture
def trial():
    """The Plug-in Gait motion trial of the repository's sample recordings."""
    path = SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"
    return path
