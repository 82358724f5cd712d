"""An independent cross-check of the nonlinear dynamics against MuJoCo."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from pendula import Chain

mujoco = pytest.importorskip("mujoco")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from mujoco_chain import chain_xml  # noqa: E402


def test_trajectories_agree_with_mujoco(rng) -> None:  # type: ignore[no-untyped-def]
    n = 10
    chain = Chain(rng.uniform(0.5, 2, n), rng.uniform(0.05, 0.2, n), payload=1.0)
    model = mujoco.MjModel.from_xml_string(chain_xml(chain.point_masses, chain.lengths))
    data = mujoco.MjData(model)
    phi0 = rng.uniform(-0.4, 0.4, n)
    data.qpos[:] = np.diff(phi0, prepend=0.0)  # hinge angles are relative
    mujoco.mj_forward(model, data)
    out = [data.qpos.copy()]
    every = 500
    for k in range(int(round(1.0 / model.opt.timestep))):
        mujoco.mj_step(model, data)
        if (k + 1) % every == 0:
            out.append(data.qpos.copy())
    theirs = np.cumsum(np.array(out), axis=1)
    t = np.arange(len(out)) * every * model.opt.timestep
    ours = chain.simulate(t, nonlinear=True, phi0=phi0, rtol=1e-12, atol=1e-14).angles
    assert np.abs(ours - theirs).max() < 1e-6
