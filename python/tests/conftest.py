"""Shared fixtures of the dtd3 module's tests (run by ctest: python/CMakeLists.txt)."""
import os
import subprocess

import pytest


def make_checkpoint(directory, *settings):
    """A checkpoint written without a cluster (python/tests/make_checkpoint.cc)."""
    tool = os.environ["DTD3_MAKE_CHECKPOINT"]
    subprocess.run([tool, str(directory), *settings], check=True, timeout=120)
    return str(directory)


@pytest.fixture(scope="session")
def raw_checkpoint(tmp_path_factory):
    """The defaults' agent (a raw policy state: no perception front end)."""
    return make_checkpoint(tmp_path_factory.mktemp("ckpt") / "raw")


@pytest.fixture(scope="session")
def pag_kf_checkpoint(tmp_path_factory):
    """TD3 with PAG-KF in front (its state is the observation plus 15 fused values)."""
    return make_checkpoint(tmp_path_factory.mktemp("ckpt") / "pag_kf", "perception.pag_kf=true", "agent.kind=TD3")
