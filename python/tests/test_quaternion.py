"""The committed quaternion-base model (generated/reference_quat) from Python: its manifest's
conventions and sizes (nq = 7 + n, nv = 6 + n), no Euler rate kernels, and its kernels against
the Euler-angle reference through the velocity map nu = J(xi) xi_dot (B_euler = J^T B_quat J,
the same energy), which neither model's code computes."""

import numpy as np
import pytest


@pytest.fixture(scope="module")
def quat(ars_module):
    return ars_module.load(ars_module.data_dir() / "generated" / "reference_quat")


def _euler_to_quaternion_map(roll, pitch, yaw, n):
    """q_WB of R = Rz(yaw) Ry(pitch) Rx(roll), scalar first, and J with nu = J xi_dot
    (v_W = p_dot, omega_B = E(roll, pitch) (roll, pitch, yaw)_dot, joints unchanged)."""
    cr, sr, cp, sp, cy, sy = (f(a / 2) for a in (roll, pitch, yaw) for f in (np.cos, np.sin))
    q = np.array([cy * cp * cr + sy * sp * sr, cy * cp * sr - sy * sp * cr,
                  cy * sp * cr + sy * cp * sr, sy * cp * cr - cy * sp * sr])
    E = np.array([[1, 0, -np.sin(pitch)],
                  [0, np.cos(roll), np.sin(roll) * np.cos(pitch)],
                  [0, -np.sin(roll), np.cos(roll) * np.cos(pitch)]])
    J = np.eye(6 + n)
    J[3:6, 3:6] = E
    return q, J


def test_manifest_states_the_conventions(quat, reference):
    m = quat.manifest
    assert (quat.base, quat.nq, quat.nv, quat.num_joints) == ("quaternion", 12, 11, 5)
    assert (reference.base, reference.nq, reference.nv) == ("euler_zyx", 11, 11)
    assert m["coordinates"][3:7] == ["qw", "qx", "qy", "qz"]
    assert "(w, x, y, z)" in m["quaternion_convention"] and "caller's error" in m["quaternion_convention"]
    assert "world frame" in m["velocity_frames"] and "body frame" in m["velocity_frames"]
    # The Euler rate matrices do not exist on this base: NULL in the table, no entry point.
    assert "euler_rate_matrix" not in quat.kernels and "euler_rate_matrix" in reference.kernels
    assert quat.kernels["mass_matrix"].inputs == [("theta", 62, 1), ("xi", 12, 1)]
    with pytest.raises(ValueError, match=r"xi: expected shape \(12,\), found \(11,\)"):
        quat.mass_matrix(quat.default_parameters(), np.zeros(11))


def test_kernels_agree_with_the_euler_model_through_the_velocity_map(quat, reference):
    rng = np.random.default_rng(15)
    theta = reference.default_parameters()
    assert np.array_equal(theta, quat.default_parameters())
    for _ in range(5):
        p, joints = rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 5)
        roll, pitch, yaw = rng.uniform(-1.2, 1.2, 3)  # away from pitch = +-90 deg
        q, J = _euler_to_quaternion_map(roll, pitch, yaw, 5)
        xi_e = np.concatenate([p, [roll, pitch, yaw], joints])
        xi_q = np.concatenate([p, q, joints])
        xi_dot = rng.uniform(-1, 1, 11)
        nu = J @ xi_dot
        np.testing.assert_allclose(quat.body_rotation(xi_q), reference.body_rotation(xi_e), atol=1e-14)
        B_e, B_q = reference.mass_matrix(theta, xi_e), quat.mass_matrix(theta, xi_q)
        np.testing.assert_allclose(J.T @ B_q @ J, B_e, rtol=0, atol=1e-12 * abs(B_e).max())
        np.testing.assert_allclose(quat.energy(theta, xi_q, nu), reference.energy(theta, xi_e, xi_dot),
                                   rtol=0, atol=1e-12)
        # The gravity as a generalised force: g_euler = J^T g_quat.
        np.testing.assert_allclose(J.T @ quat.gravity(theta, xi_q), reference.gravity(theta, xi_e),
                                   rtol=0, atol=1e-11)
        u = rng.uniform(-1, 1, 11)
        nu_dot = quat.forward_dynamics(theta, xi_q, nu, u)
        np.testing.assert_allclose(B_q @ nu_dot + quat.bias(theta, xi_q, nu), u, rtol=0, atol=1e-10)
