"""pydq.Model: shapes, consistency between the methods, and energy conservation through
Model.dynamics integrated by scipy's DOP853."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import pydq


def test_properties(model):
    assert (model.n_bodies, model.n_joints, model.dof) == (8, 7, 7)
    assert model.n_constraints == 6 * model.n_joints - model.dof
    assert model.joint_types == ["P", "R", "R", "R", "R", "R", "R"]
    assert model.state_len == 8 + model.dof + 8 * model.n_bodies
    assert model.body_names[0] == "base" and model.body_names[-1] == "wrist_3"
    assert len(model.joint_names) == model.n_joints
    assert model.reference_gamma.shape == (model.dof,)
    assert model.total_mass > 0 and "ur10e_rail" in repr(model)


def test_initial_state_layout_2_97(model, x0):
    d, n = model.dof, model.n_bodies
    assert x0.shape == (8 + d + 8 * n,) and x0.dtype == np.float64
    assert np.allclose(x0[:8], [1, 0, 0, 0, 0, 0, 0, 0])  # base pose q_{o_1/I}
    assert np.array_equal(x0[8 : 8 + d], model.reference_gamma)  # Γ
    y = x0[8 + d :].reshape(n, 8)  # 𝒴: every body's dual velocity
    assert np.allclose(y[0], 0) and np.abs(y[2:]).max() > 0.1
    pose = pydq.DualQuaternion.from_rotation_translation(pydq.Quaternion(), [1, 2, 3])
    x = model.initial_state(model.reference_gamma, base_pose=pose)
    assert np.allclose(model.body_poses(x)[0], pose.to_array())


def test_dynamics_and_joint_accelerations_agree(model, x0):
    rng = np.random.default_rng(3)
    tau = rng.normal(size=model.dof)
    wrenches = np.zeros((model.n_bodies, 8))
    wrenches[-1, 1:4] = rng.normal(size=3)
    xdot, reactions = model.dynamics(x0, tau, wrenches)
    d = model.dof
    assert xdot.shape == x0.shape and reactions.shape == (model.n_constraints,)
    base_acc, gamma_ddot = model.joint_accelerations(x0, tau, wrenches)
    assert np.allclose(base_acc, xdot[8 + d : 16 + d], atol=1e-12)
    assert gamma_ddot.shape == (d,)
    # Γ̇ of the state derivative is the joint rates the state was built from.
    assert np.allclose(xdot[8 : 8 + d], [0, 0.3, 0, 0, 0, 0, 0], atol=1e-12)
    # Linear in the actuation: Γ̈(τ) − Γ̈(0) doubles with τ.
    g0 = model.joint_accelerations(x0)[1]
    g2 = model.joint_accelerations(x0, 2 * tau, 2 * wrenches)[1]
    assert np.allclose(g2 - g0, 2 * (gamma_ddot - g0), rtol=1e-9, atol=1e-12)


def test_arrays_are_read_in_c_order_whatever_their_layout(model, x0):
    # A Fortran-ordered matrix, a transposed view and a strided vector hold the same values
    # as their C-ordered copies, and give the same results: read by index, not by memory.
    rng = np.random.default_rng(5)
    tau = rng.normal(size=model.dof)
    wrenches = rng.normal(size=(model.n_bodies, 8))
    wrenches[:, [0, 4]] = 0.0
    expected = model.joint_accelerations(x0, tau, wrenches)[1]
    fortran = np.asfortranarray(wrenches)
    transposed = np.ascontiguousarray(wrenches.T).T
    strided_x = np.repeat(x0, 2)[::2]
    assert not fortran.flags.c_contiguous and not strided_x.flags.c_contiguous
    for w, x in [(fortran, x0), (transposed, x0), (wrenches, strided_x)]:
        assert np.array_equal(model.joint_accelerations(x, tau, w)[1], expected)
    # And the layout is the values': the wrenches transposed in memory but not in value differ.
    swapped = np.ascontiguousarray(wrenches).ravel(order="F").reshape(wrenches.shape)
    assert not np.allclose(model.joint_accelerations(x0, tau, swapped)[1], expected)


def test_jacobian_maps_joint_rates_to_body_velocity(model, x0):
    d, n = model.dof, model.n_bodies
    jac = model.jacobian(x0, "wrist_3")
    assert jac.shape == (8, d)
    assert np.array_equal(jac, model.jacobian(x0, n - 1))
    # Base at rest: the end effector's velocity is J Γ̇ (2.55).
    y_ee = x0[8 + d + 8 * (n - 1) :]
    assert np.allclose(jac @ [0, 0.3, 0, 0, 0, 0, 0], y_ee, atol=1e-12)
    w = model.manipulability(x0)
    jt = np.delete(jac, [0, 4], axis=0)
    assert w == pytest.approx(np.sqrt(np.linalg.det(jt @ jt.T)), rel=1e-9)
    assert model.manipulability(x0, "wrist_3") == w


def test_poses_and_diagnostics(model, x0):
    poses = model.body_poses(x0)
    assert poses.shape == (model.n_bodies, 8)
    assert np.allclose(np.linalg.norm(poses[:, :4], axis=1), 1)
    assert model.kinetic_energy(x0) > 0
    assert model.dual_momentum(x0).shape == (8,)
    com = model.center_of_mass(x0)
    assert com.shape == (3,) and np.all(np.isfinite(com))


def test_energy_is_conserved_through_dynamics_with_dop853(model, x0):
    """Free response of Table 5.10 (Sec. 5.3.2): no input, 2 s, DOP853 at rtol 1e-11."""
    e0, h0 = model.kinetic_energy(x0), model.dual_momentum(x0)
    sol = solve_ivp(
        lambda t, x: model.dynamics(x)[0], (0.0, 2.0), x0, method="DOP853", rtol=1e-11, atol=1e-13
    )
    assert sol.success, sol.message
    x1 = sol.y[:, -1]
    drift = abs(model.kinetic_energy(x1) - e0) / e0
    print(f"DOP853: {sol.nfev} evaluations, energy drift {drift:.2e}")
    assert drift < 1e-8
    # The arm moved, and the angular momentum (dual part) held.
    assert np.abs(x1[8 : 8 + model.dof] - x0[8 : 8 + model.dof]).max() > 0.1
    assert np.allclose(model.dual_momentum(x1)[4:], h0[4:], atol=1e-7 * np.abs(h0).max())
