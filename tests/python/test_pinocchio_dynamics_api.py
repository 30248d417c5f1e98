"""The dynamics API of the wheel (`Model.inverse_dynamics`, `mass_matrix`, `nonlinear_effects`,
`generalized_forces`, `momentum_matrix`, `generalized_jacobian`) against Pinocchio's `rnea`,
`crba`, `nonLinearEffects` and `computeCentroidalMap`, on every model in models/ and on the
random trees of every joint type of test_pinocchio_oracle.py, with the same twins and samples.

Generalized coordinates: ours are `ν = [v_b, ω_b, Γ̇]` with forces `[f_b, τ_b, Q_Γ]`,
Pinocchio's the free flyer's LOCAL `[v; ω]` and each joint's own velocity, which differ from
ours only in the order of the S joints' angles (`Twin._coords`), so every comparison permutes
our rows and columns by `order`. Tolerance: 1e-10, relative as `max |ours − Pinocchio|` over
the norm of Pinocchio's array. Forward dynamics closes the loop: `M ν̇ + c = Q` with our
accelerations, and the generalized Jacobian gives the end effector's velocity when the
momentum is zero.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pydq
import pytest

import pinocchio_twin as pt
from conftest import MODELS, RANDOM_TREES
from test_pinocchio_oracle import random_samples

TOLERANCE = 1e-10
SAMPLES = 10

SOURCES = [pytest.param(m, id=m.stem) for m in MODELS] + [
    pytest.param(t, id=f"random-tree-{t[0]}-seed-{t[1]}") for t in RANDOM_TREES
]


def order(twin: pt.Twin) -> np.ndarray:
    """Our generalized index of each of Pinocchio's: the base's six, then Γ's in Pinocchio's
    joint-coordinate order."""
    d = twin.json["dof"]
    return np.concatenate([np.arange(6), 6 + twin._coords(list(range(d)), frozenset())]).astype(int)


def state(model: pydq.Model, sample: dict) -> np.ndarray:
    pose, twist = sample["base_pose"], sample["base_velocity"]
    return model.initial_state(
        sample["gamma"],
        sample["gamma_dot"],
        base_pose=pydq.DualQuaternion.from_rotation_translation(
            pose["rotation"], pose["translation"]
        ),
        base_velocity=pydq.DualQuaternion.pure(twist["angular"], twist["linear"]),
    )


def wrenches(model: pydq.Model, sample: dict) -> np.ndarray:
    w = np.zeros((model.n_bodies, 8))
    for b, wrench in enumerate(sample["body_wrenches"], start=1):
        w[b] = pydq.DualQuaternion.pure(wrench["force"], wrench["torque"]).to_array()
    return w


def rel(ours: np.ndarray, theirs: np.ndarray) -> float:
    scale = np.linalg.norm(theirs)
    diff = np.max(np.abs(ours - theirs)) if theirs.size else 0.0
    return diff / scale if scale > 0 else diff


def full(m: np.ndarray) -> np.ndarray:
    """Pinocchio fills the upper triangle of its mass matrix."""
    return np.triu(m) + np.triu(m, 1).T


@pytest.mark.parametrize("source", SOURCES)
def test_inverse_dynamics_matches_rnea(oracle, source):
    data, model, twin = oracle(source)
    ix, rng = order(twin), np.random.default_rng(17)
    worst = 0.0
    for sample in random_samples(model, SAMPLES, 5):
        x = state(model, sample)
        gamma_ddot = rng.uniform(-1, 1, model.dof)
        base_acc = rng.uniform(-1, 1, 6)  # [v̇; ω̇]
        acc = pydq.DualQuaternion.pure(base_acc[3:], base_acc[:3])
        w = wrenches(model, sample)
        tau, base_wrench = model.inverse_dynamics(x, gamma_ddot, acc, w)
        q_ours = model.generalized_forces(x, tau, base_wrench)[ix]
        q, v = twin.configuration(sample), twin.velocity(sample)
        a = np.concatenate([base_acc, twin._coords(list(gamma_ddot), frozenset())])
        theirs = pin.rnea(twin.model, twin.data, q, v, a, twin.external_forces(sample))
        worst = max(worst, rel(q_ours, theirs))
        # The base wrench is Pinocchio's free-flyer force itself, [f; τ].
        assert np.allclose(q_ours[:6], np.concatenate([base_wrench[1:4], base_wrench[5:8]]))
    print(f"\n{data['name']}: inverse dynamics, max relative error {worst:.1e}")
    assert worst <= TOLERANCE


@pytest.mark.parametrize("source", SOURCES)
def test_mass_matrix_and_nonlinear_effects_match_crba_and_rnea(oracle, source):
    data, model, twin = oracle(source)
    ix = order(twin)
    worst_m = worst_c = 0.0
    for sample in random_samples(model, SAMPLES, 9):
        x = state(model, sample)
        q, v = twin.configuration(sample), twin.velocity(sample)
        m_ours = model.mass_matrix(x)[np.ix_(ix, ix)]
        worst_m = max(worst_m, rel(m_ours, full(pin.crba(twin.model, twin.data, q))))
        c_ours = model.nonlinear_effects(x)[ix]
        worst_c = max(worst_c, rel(c_ours, pin.nonLinearEffects(twin.model, twin.data, q, v)))
        # With the exogenous wrenches: Pinocchio's RNEA at zero acceleration.
        c_w = model.nonlinear_effects(x, wrenches(model, sample))[ix]
        zero = np.zeros(twin.model.nv)
        theirs = pin.rnea(twin.model, twin.data, q, v, zero, twin.external_forces(sample))
        worst_c = max(worst_c, rel(c_w, theirs))
    print(f"\n{data['name']}: mass matrix {worst_m:.1e}, nonlinear effects {worst_c:.1e}")
    assert worst_m <= TOLERANCE
    assert worst_c <= TOLERANCE


@pytest.mark.parametrize("source", SOURCES)
def test_momentum_matrix_matches_the_centroidal_map(oracle, source):
    data, model, twin = oracle(source)
    ix = order(twin)
    worst = 0.0
    for sample in random_samples(model, SAMPLES, 13):
        x = state(model, sample)
        q = twin.configuration(sample)
        theirs = pin.computeCentroidalMap(twin.model, twin.data, q)
        worst = max(worst, rel(model.momentum_matrix(x)[:, ix], theirs))
    print(f"\n{data['name']}: momentum matrix, max relative error {worst:.1e}")
    assert worst <= TOLERANCE


@pytest.mark.parametrize("source", SOURCES)
def test_the_equations_of_motion_hold_for_our_forward_dynamics(oracle, source):
    """`M ν̇ + c(x, w) = Q(τ, W_b)` with ν̇ from `joint_accelerations`, relative to the largest
    of the three terms: on the rail's 1e12 kg base, `M ν̇` and `c` are some 1e12 times `Q`
    and cancel to it."""
    data, model, _ = oracle(source)
    worst = 0.0
    for sample in random_samples(model, SAMPLES, 21):
        x, w = state(model, sample), wrenches(model, sample)
        b = sample["base_wrench"]
        base_wrench = pydq.DualQuaternion.pure(b["force"], b["torque"])
        tau = sample["joint_actuation"]
        acc, gamma_ddot = model.joint_accelerations(x, tau, w, base_wrench)
        nu_dot = np.concatenate([acc[5:8], acc[1:4], gamma_ddot])
        m_nu_dot, c = model.mass_matrix(x) @ nu_dot, model.nonlinear_effects(x, w)
        q = model.generalized_forces(x, tau, base_wrench)
        scale = max(np.linalg.norm(m_nu_dot), np.linalg.norm(c), np.linalg.norm(q))
        worst = max(worst, np.max(np.abs(m_nu_dot + c - q)) / scale)
    print(f"\n{data['name']}: M ν̇ + c − Q, max relative error {worst:.1e}")
    assert worst <= TOLERANCE


@pytest.mark.parametrize("source", SOURCES)
def test_the_generalized_jacobian_gives_the_velocity_at_zero_momentum(oracle, source):
    """With the base moving as zero momentum requires (solved from Pinocchio's centroidal map),
    the last body's dual velocity in the state is `J* Γ̇`."""
    data, model, twin = oracle(source)
    ix = order(twin)
    worst = 0.0
    for sample in random_samples(model, SAMPLES, 27):
        q = twin.configuration(sample)
        a = pin.computeCentroidalMap(twin.model, twin.data, q)
        v_joints = twin._coords(sample["gamma_dot"], frozenset())
        base = np.linalg.solve(a[:, :6], -a[:, 6:] @ v_joints)  # [v_b; ω_b]
        sample = dict(sample, base_velocity={"linear": base[:3], "angular": base[3:]})
        x = state(model, sample)
        assert np.linalg.norm(model.momentum_matrix(x)[:, ix] @ np.concatenate([base, v_joints])) \
            <= 1e-9 * np.linalg.norm(a[:, 6:] @ v_joints)
        last = model.n_bodies - 1
        ours = model.generalized_jacobian(x) @ np.asarray(sample["gamma_dot"])
        k = model.state_len - 8 * (model.n_bodies - last)
        y = x[k : k + 8]
        expected = np.concatenate([y[1:4], y[5:8]])
        worst = max(worst, rel(ours, expected))
    print(f"\n{data['name']}: generalized Jacobian, max relative error {worst:.1e}")
    assert worst <= 1e-9


def test_inverse_dynamics_returns_the_reactions_of_forward_dynamics(oracle):
    _, model, _ = oracle(MODELS[0])
    sample = random_samples(model, 1, 31)[0]
    x, w = state(model, sample), wrenches(model, sample)
    tau = np.asarray(sample["joint_actuation"])
    x_dot, reactions = model.dynamics(x, tau, w)
    acc, gamma_ddot = model.joint_accelerations(x, tau, w)
    tau_back, base_back, reactions_back = model.inverse_dynamics(
        x, gamma_ddot, acc, w, reactions=True
    )
    assert rel(tau_back, tau) <= TOLERANCE
    assert np.max(np.abs(base_back)) <= 1e-9 * max(1.0, np.linalg.norm(tau))
    assert rel(reactions_back, reactions) <= 1e-9
    assert len(model.inverse_dynamics(x, gamma_ddot)) == 2


def test_the_api_refuses_arrays_of_the_wrong_shape(oracle):
    _, model, _ = oracle(MODELS[0])
    x = model.initial_state(np.zeros(model.dof))
    with pytest.raises(ValueError, match="gamma_ddot: expected shape"):
        model.inverse_dynamics(x, np.zeros(model.dof + 1))
    with pytest.raises(ValueError, match="x: expected shape"):
        model.mass_matrix(x[:-1])
    with pytest.raises(ValueError, match="wrenches: expected shape"):
        model.nonlinear_effects(x, np.zeros((model.n_bodies, 6)))
    with pytest.raises(ValueError, match="body"):
        model.generalized_jacobian(x, model.n_bodies)
    assert model.mass_matrix(x).shape == (6 + model.dof, 6 + model.dof)
    assert model.momentum_matrix(x).shape == (6, 6 + model.dof)
    assert model.generalized_jacobian(x, 0).shape == (6, model.dof)
