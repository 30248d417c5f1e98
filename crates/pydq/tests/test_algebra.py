"""Quaternion and dual-quaternion identities, checked from Python against numpy."""

import numpy as np
import pytest

import pydq
from pydq import DualQuaternion, Quaternion

RNG = np.random.default_rng(7)


def random_quaternion() -> Quaternion:
    return Quaternion(RNG.normal(size=4))


def random_dq() -> DualQuaternion:
    return DualQuaternion(RNG.normal(size=8))


def random_pose() -> DualQuaternion:
    q = Quaternion.from_axis_angle(RNG.normal(size=3), RNG.uniform(-3, 3))
    return DualQuaternion.from_rotation_translation(q, RNG.normal(size=3))


def close(a, b, tol=1e-12):
    return np.allclose(np.asarray(a), np.asarray(b), atol=tol, rtol=0)


@pytest.mark.parametrize("_", range(5))
def test_products_are_associative(_):
    a, b, c = random_dq(), random_dq(), random_dq()
    assert close((a * b) * c, a * (b * c))
    p, q, r = random_quaternion(), random_quaternion(), random_quaternion()
    assert close((p * q) * r, p * (q * r))


@pytest.mark.parametrize("_", range(5))
def test_conjugate_of_a_product_reverses_it(_):
    a, b = random_dq(), random_dq()
    assert close((a * b).conj(), b.conj() * a.conj())
    p, q = random_quaternion(), random_quaternion()
    assert close((p * q).conj(), q.conj() * p.conj())


@pytest.mark.parametrize("_", range(5))
def test_poses_are_unit_and_compose_as_matrices(_):
    a, b = random_pose(), random_pose()
    assert abs(a.real.norm() - 1) < 1e-14
    assert abs(a.real.dot(a.dual)) < 1e-14  # the second unit constraint under (2.25)
    assert close(a * a.conj(), DualQuaternion.identity())
    assert close((a * b).to_matrix(), a.to_matrix() @ b.to_matrix())
    p = RNG.normal(size=3)
    assert close(a.transform_point(p), (a.to_matrix() @ np.append(p, 1))[:3])
    assert close(DualQuaternion.from_matrix(a.to_matrix()).to_matrix(), a.to_matrix())


@pytest.mark.parametrize("_", range(5))
def test_log_and_exp_are_inverse(_):
    a = random_pose()
    assert close(a.log().exp(), a)
    xi = DualQuaternion.pure(RNG.uniform(-1, 1, size=3), RNG.normal(size=3))
    assert close(xi.exp().log(), xi)
    q = Quaternion.from_axis_angle(RNG.normal(size=3), 1.0)
    assert close(q.log().exp(), q)


def test_operator_matrices_of_2_20():
    a, b = random_dq(), random_dq()
    assert close(a.left_matrix() @ b.to_array(), (a * b).to_array())
    assert close(b.right_matrix() @ a.to_array(), (a * b).to_array())
    p, q = random_quaternion(), random_quaternion()
    assert close(p.left_matrix() @ q.to_array(), (p * q).to_array())
    assert close(q.right_matrix() @ p.to_array(), (p * q).to_array())
    assert a.left_matrix().shape == (8, 8)


def test_dot_cross_circle_swap_of_table_2_4():
    a, b = random_dq(), random_dq()
    assert close(a.dot(b), (a.conj() * b + b.conj() * a) * 0.5)
    assert close(a.cross(b), (a * b - b.conj() * a.conj()) * 0.5)
    assert a.circle(b) == pytest.approx(float(a.to_array() @ b.to_array()), abs=1e-12)
    assert a.norm() == pytest.approx(np.linalg.norm(a.to_array()), abs=1e-12)
    assert close(a.swap().to_array(), np.r_[a.to_array()[4:], a.to_array()[:4]])
    assert close(a + b - b, a)
    assert close(2.0 * a, a + a)
    assert close(-a, a * -1.0)
    assert close(a / 2.0, a * 0.5)


def test_translation_frames_and_rotation():
    q = Quaternion.from_axis_angle([0, 0, 1], np.pi / 2)
    pose = DualQuaternion.from_rotation_translation(q, [1, 0, 0])
    assert close(pose.translation(), [1, 0, 0])
    assert close(pose.transform_point([1, 0, 0]), [1, 1, 0])
    local = DualQuaternion.from_rotation_translation(q, [1, 0, 0], frame="local")
    assert close(local.translation("local"), [1, 0, 0])
    assert close(local.translation(), q.rotate([1, 0, 0]))
    assert close(q.to_matrix() @ [1, 0, 0], [0, 1, 0])
    assert close(pose.rotation(), q)


def test_arrays_and_constructors():
    assert close(Quaternion(), [1, 0, 0, 0])
    assert close(DualQuaternion(), [1, 0, 0, 0, 0, 0, 0, 0])
    v = np.arange(8.0)
    d = DualQuaternion(v)
    assert close(d.to_array(), v) and close(d.real, v[:4]) and close(d.dual, v[4:])
    assert close(DualQuaternion.from_parts(v[:4], Quaternion(v[4:])), v)
    assert close(DualQuaternion(list(v)), v)  # sequences of numbers convert
    strided = np.tile(v, 2)[::2]  # a non-contiguous view: copied, not refused
    assert not strided.flags.c_contiguous
    assert close(DualQuaternion(strided), [0, 2, 4, 6, 0, 2, 4, 6])
    assert d == DualQuaternion(v) and not (d == 3)
    assert np.asarray(d).dtype == np.float64
    assert "DualQuaternion" in repr(d) and "Quaternion" in repr(d.real)
    assert isinstance(pydq.__version__, str)
