"""A planar MuJoCo model of a pendulum chain (hinge joints on a slider), for cross-checks
and benchmarks. Shared by ``tests/test_mujoco.py`` and ``benchmarks/bench_nonlinear.py``."""

from __future__ import annotations

from typing import Any

import numpy as np


def chain_xml(
    masses: np.ndarray, lengths: np.ndarray, g: float = 9.81, dt: float = 1e-4, slider: bool = False
) -> str:
    """MJCF of point masses on massless links; hinge ``i`` holds the angle of link ``i``
    relative to link ``i - 1`` (about +y, so that x = -l sin(phi) as in pendula)."""
    body = ""
    close = ""
    offset = 0.0  # each body sits at the end of the previous link
    for m, ell in zip(masses, lengths, strict=True):
        body += (
            f'<body pos="0 0 {-offset:.17g}">'
            '<joint type="hinge" axis="0 1 0" pos="0 0 0"/>'
            f'<inertial pos="0 0 {-ell:.17g}" mass="{m:.17g}" diaginertia="1e-12 1e-12 1e-12"/>'
        )
        close += "</body>"
        offset = float(ell)
    cart_open = (
        '<body name="cart"><joint name="slide" type="slide" axis="1 0 0"/>'
        '<inertial pos="0 0 0" mass="1" diaginertia="1e-6 1e-6 1e-6"/>'
        if slider
        else '<body name="cart">'
    )
    return (
        f'<mujoco><option timestep="{dt:.17g}" integrator="RK4" gravity="0 0 {-g:.17g}">'
        '<flag contact="disable"/></option><worldbody>'
        f"{cart_open}{body}{close}</body></worldbody></mujoco>"
    )


def chain_model(masses: np.ndarray, lengths: np.ndarray, g: float = 9.81, dt: float = 1e-4) -> Any:
    """The same model built with ``mujoco.MjSpec`` (no XML nesting limit: long chains)."""
    import mujoco

    spec = mujoco.MjSpec()
    spec.option.timestep = dt
    spec.option.gravity = [0.0, 0.0, -g]
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    parent = spec.worldbody
    offset = 0.0
    for m, ell in zip(masses, lengths, strict=True):
        body = parent.add_body(
            pos=[0, 0, -offset],
            mass=float(m),
            ipos=[0, 0, -float(ell)],
            inertia=[1e-12, 1e-12, 1e-12],
        )
        body.add_joint(type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 1, 0])
        parent = body
        offset = float(ell)
    return spec.compile()
