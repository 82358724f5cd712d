"""The chains of pendula as Pinocchio models, and the maps between the two sets of
coordinates (shared by tests/test_pinocchio.py and benchmarks/bench_rigid_dynamics.py).

Planar: one revolute joint about y per link (``JointModelRY``; angles relative to the
parent, ``q_k = phi_k - phi_{k-1}``). Spherical: two revolutes per link (about y, then the
new x: a universal joint). Each link's body carries the link mass at its centre with its
transverse inertia ``diag(J, J, 0)`` and the bob at the link's end with ``diag(B, B, 0)``:
no inertia about the link's own axis, the model of pendula's spherical chains (the ball
joints leave each body's axial spin free and decoupled, zero here). With
``cart=True`` prismatic joints along x (and y) come first, carrying a cart of 1 kg.

The cart's prescribed acceleration ``a`` is applied either through the constrained
formulation (CRBA and the nonlinear effects with the cart joints, solved for the chain's
accelerations) or, equivalently in the cart's frame, as gravity ``g - a`` on the fixed-base
chain (then Pinocchio's ABA applies directly).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

__all__ = [
    "chain_model",
    "to_pinocchio",
    "from_pinocchio",
    "direction_jacobians",
    "pin_accelerations",
    "gravity_aba",
    "constrained_accelerations",
    "drag_forces",
]


def _ry(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rx(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def chain_model(
    bob_masses, lengths, bodies, spherical: bool = False, cart: bool = False
) -> tuple[pin.Model, list[int]]:
    """The Pinocchio model and the joint id carrying each link's body."""
    model = pin.Model()
    parent = 0
    if cart:
        axes = [pin.JointModelPX()] + ([pin.JointModelPY()] if spherical else [])
        for k, joint in enumerate(axes):
            parent = model.addJoint(parent, joint, pin.SE3.Identity(), f"cart{k}")
        model.appendBodyToJoint(
            parent, pin.Inertia(1.0, np.zeros(3), np.eye(3)), pin.SE3.Identity()
        )
    place = pin.SE3.Identity()
    ids = []
    for k, ell in enumerate(lengths):
        jid = model.addJoint(parent, pin.JointModelRY(), place, f"link{k}_y")
        if spherical:
            jid = model.addJoint(jid, pin.JointModelRX(), pin.SE3.Identity(), f"link{k}_x")
        j, b = bodies.link_inertias[k], bodies.bob_inertias[k]
        inertia = pin.Inertia(
            float(bodies.link_masses[k]),
            np.array([0.0, 0.0, -bodies.link_centers[k] * ell]),
            np.diag([j, j, 0.0]),
        )
        inertia += pin.Inertia(
            float(bob_masses[k]), np.array([0.0, 0.0, -ell]), np.diag([b, b, 0.0])
        )
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        ids.append(jid)
        parent = jid
        place = pin.SE3(np.eye(3), np.array([0.0, 0.0, -ell]))
    return model, ids


def directions(alpha, beta) -> np.ndarray:
    cb = np.cos(beta)
    return np.stack((-np.sin(alpha) * cb, -np.sin(beta), -np.cos(alpha) * cb), axis=-1)


def to_pinocchio(alpha, beta) -> np.ndarray:
    """Pinocchio's relative universal-joint angles with the same link directions."""
    e = directions(np.asarray(alpha), np.asarray(beta))
    rot = np.eye(3)
    q = []
    for k in range(e.shape[0]):
        d = rot.T @ e[k]
        q2 = float(np.arcsin(np.clip(d[1], -1, 1)))
        q1 = float(np.arctan2(-d[0], -d[2]))
        q += [q1, q2]
        rot = rot @ _ry(q1) @ _rx(q2)
    return np.array(q)


def from_pinocchio(model, data, ids, q) -> tuple[np.ndarray, np.ndarray]:
    """pendula's absolute angles (alpha, beta) of the links of a Pinocchio configuration."""
    pin.forwardKinematics(model, data, q)
    e = np.array([data.oMi[j].rotation @ np.array([0.0, 0.0, -1.0]) for j in ids])
    return np.arctan2(-e[:, 0], -e[:, 2]), np.arcsin(np.clip(-e[:, 1], -1, 1))


def _tangents(alpha, beta) -> tuple[np.ndarray, np.ndarray]:
    sa, ca, sb, cb = np.sin(alpha), np.cos(alpha), np.sin(beta), np.cos(beta)
    return np.stack((-ca, 0 * ca, sa), 1), np.stack((sa * sb, -cb, ca * sb), 1)


def direction_jacobians(model, data, ids, q, alpha, beta) -> np.ndarray:
    """``dq/d(angles)``, ``(nv, 2n)`` (angles ordered alpha_1, beta_1, alpha_2, ...): solves
    ``E_pin J = E`` where ``E_pin``, ``E`` map each set of rates to the links' ``e'``."""
    n = len(ids)
    pin.computeJointJacobians(model, data, q)
    e = directions(alpha, beta)
    ta, tb = _tangents(alpha, beta)
    e_pin = np.zeros((3 * n, model.nv))
    e_own = np.zeros((3 * n, 2 * n))
    for k, jid in enumerate(ids):
        ang = pin.getJointJacobian(model, data, jid, pin.ReferenceFrame.WORLD)[3:]
        x, y, z = e[k]
        cross = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
        e_pin[3 * k : 3 * k + 3] = -cross @ ang  # e' = w x e
        e_own[3 * k : 3 * k + 3, 2 * k] = np.cos(beta[k]) * ta[k]
        e_own[3 * k : 3 * k + 3, 2 * k + 1] = tb[k]
    return np.linalg.lstsq(e_pin, e_own, rcond=None)[0]


def pin_accelerations(model, data, ids, q, v, a, alpha, beta, da, db):
    """pendula's angle accelerations from Pinocchio's ``(q, v, a)`` through the links' world
    direction accelerations ``e'' = w' x e + w x (w x e)``."""
    pin.forwardKinematics(model, data, q, v, a)
    e = directions(alpha, beta)
    ta, tb = _tangents(alpha, beta)
    out_a, out_b = np.empty(len(ids)), np.empty(len(ids))
    for k, jid in enumerate(ids):
        rot = data.oMi[jid].rotation
        w, wd = rot @ data.v[jid].angular, rot @ data.a[jid].angular
        edd = np.cross(wd, e[k]) + np.cross(w, np.cross(w, e[k]))
        sb, cb = np.sin(beta[k]), np.cos(beta[k])
        out_a[k] = (edd @ ta[k] + 2 * sb * da[k] * db[k]) / cb
        out_b[k] = edd @ tb[k] - sb * cb * da[k] ** 2
    return out_a, out_b


def drag_forces(model, data, ids, q, v, lengths, cd, cart_velocity):
    """Horizontal drag ``-cd V`` on each bob as Pinocchio external forces (local frames)."""
    pin.forwardKinematics(model, data, q, v)
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    for k, jid in enumerate(ids):
        rot = data.oMi[jid].rotation
        p = np.array([0.0, 0.0, -lengths[k]])
        vel = rot @ (data.v[jid].linear + np.cross(data.v[jid].angular, p))
        vel[:2] += cart_velocity
        f_world = -cd[k] * np.array([vel[0], vel[1], 0.0])
        f = rot.T @ f_world
        fext[jid] = pin.Force(f, np.cross(p, f))
    return fext


def gravity_aba(model, data, q, v, cart_acc, g, tau=None, fext=None) -> np.ndarray:
    """ABA of the fixed-base chain in the cart's frame: gravity ``g - a_cart``."""
    a = np.zeros(3)
    a[: len(cart_acc)] = cart_acc
    model.gravity.linear = np.array([0.0, 0.0, -g]) - a
    tau = np.zeros(model.nv) if tau is None else tau
    if fext is None:
        return pin.aba(model, data, q, v, tau).copy()
    return pin.aba(model, data, q, v, tau, fext).copy()


def constrained_accelerations(model, data, q_chain, v_chain, cart_acc, cart_vel, g):
    """The chain's accelerations with the cart joints' accelerations prescribed: CRBA and
    the nonlinear effects of the model with the cart, ``M_qq q'' = -h_q - M_qc a_c``."""
    nc = len(cart_acc)
    model.gravity.linear = np.array([0.0, 0.0, -g])
    q = np.concatenate((np.zeros(nc), q_chain))
    v = np.concatenate((cart_vel, v_chain))
    m = pin.crba(model, data, q)
    m = np.triu(m) + np.triu(m, 1).T
    h = pin.nonLinearEffects(model, data, q, v)
    return np.linalg.solve(m[nc:, nc:], -h[nc:] - m[nc:, :nc] @ np.asarray(cart_acc)), m[nc:, nc:]


def ball_joint_model(bob_masses, lengths, bodies) -> tuple[pin.Model, list[int]]:
    """The spherical chain with true 3-DOF ball joints (``JointModelSpherical``) and the
    bob's full isotropic inertia ``B 1`` (its inertia about the link's axis included; the
    link keeps ``diag(J, J, 0)``): each body's axial spin is then a free degree of freedom
    (needs ``B > 0``)."""
    model = pin.Model()
    parent, place, ids = 0, pin.SE3.Identity(), []
    for k, ell in enumerate(lengths):
        jid = model.addJoint(parent, pin.JointModelSpherical(), place, f"ball{k}")
        j, b = bodies.link_inertias[k], bodies.bob_inertias[k]
        inertia = pin.Inertia(
            float(bodies.link_masses[k]),
            np.array([0.0, 0.0, -bodies.link_centers[k] * ell]),
            np.diag([j, j, 0.0]),
        )
        inertia += pin.Inertia(float(bob_masses[k]), np.array([0.0, 0.0, -ell]), b * np.eye(3))
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        ids.append(jid)
        parent, place = jid, pin.SE3(np.eye(3), np.array([0.0, 0.0, -ell]))
    return model, ids


def ball_joint_state(alpha, beta, da, db) -> tuple[np.ndarray, np.ndarray]:
    """Quaternions (x, y, z, w per joint) and local relative angular velocities of the
    ball-joint chain with pendula's link directions and rates and no spin about any link."""
    e = directions(np.asarray(alpha), np.asarray(beta))
    ta, tb = _tangents(np.asarray(alpha), np.asarray(beta))
    q, v = [], []
    rot_prev, w_prev = np.eye(3), np.zeros(3)
    for k in range(e.shape[0]):
        rot = _ry(alpha[k]) @ _rx(-beta[k])  # takes (0, 0, -1) to e_k
        edot = np.cos(beta[k]) * da[k] * ta[k] + db[k] * tb[k]
        w = np.cross(e[k], edot)  # no spin
        q.append(pin.Quaternion(rot_prev.T @ rot).coeffs())
        v.append(rot.T @ (w - w_prev))
        rot_prev, w_prev = rot, w
    return np.concatenate(q), np.concatenate(v)


def quaternion_rates(q, v) -> np.ndarray:
    """``q' = q (0, w) / 2`` per joint (``w`` the local angular velocity), x, y, z, w order."""
    out = np.empty_like(q)
    for k in range(q.size // 4):
        x, y, z, s = q[4 * k : 4 * k + 4]
        wx, wy, wz = v[3 * k : 3 * k + 3]
        out[4 * k : 4 * k + 4] = 0.5 * np.array(
            [
                s * wx + y * wz - z * wy,
                s * wy + z * wx - x * wz,
                s * wz + x * wy - y * wx,
                -x * wx - y * wy - z * wz,
            ]
        )
    return out
