"""dtd3 export loaded by PyTorch's torch.jit.load (skipped where python3-torch is not installed)."""
import json
import os
import subprocess

import numpy as np
import pytest

import dtd3

torch = pytest.importorskip("torch")


def test_the_exported_module_gives_the_checkpoints_actions(raw_checkpoint, tmp_path):
    out = tmp_path / "export"
    subprocess.run([os.environ["DTD3_BIN"], "export", "--checkpoint", raw_checkpoint, "--out", str(out)], check=True,
                   timeout=120, stdout=subprocess.DEVNULL)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["state_dim"] == 72 and manifest["front_end"] == "none"
    assert manifest["state_names"] == dtd3.make_env("").observation_names
    actor = torch.jit.load(str(out / "actor.pt"))
    obs = np.fromfile(raw_checkpoint + ".probe_obs.f32", np.float32).reshape(-1, 72)
    expected = np.fromfile(raw_checkpoint + ".probe_actions.f32", np.float32).reshape(-1, 2)
    with torch.no_grad():
        actions = actor(torch.from_numpy(obs)).numpy()
    np.testing.assert_allclose(actions, expected, rtol=0, atol=1e-5)
