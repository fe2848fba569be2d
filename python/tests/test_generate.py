"""generate -> load -> call for a URDF model (the Unitree Z1 on a quadrotor), checked against
physical laws through other kernels of the same model and finite differences; the
generator's errors."""

import numpy as np
import pytest


@pytest.fixture(scope="module")
def z1(ars_module, source_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("z1_quad")
    manifest = ars_module.generate(source_dir / "models" / "z1_quad.yaml", out, single_precision=True)
    assert manifest == out / "z1_quad.json"
    assert (out / "libars_model_z1_quad.so").is_file()
    return ars_module.load(manifest)


def test_round_trip_model(z1):
    assert (z1.name, z1.dof, z1.num_joints) == ("z1_quad", 12, 6)
    assert len(z1.kernels) == len(z1.manifest["entry_points"])
    assert "mass_matrix_f" in z1.kernels  # the float kernels, from the same library


def state(seed, dof):
    rng = np.random.default_rng(seed)
    xi = rng.uniform(-0.8, 0.8, dof)
    xi[:3] = rng.uniform(-2, 2, 3)
    return xi, rng.uniform(-1, 1, dof)


def test_mass_matrix_is_the_kinetic_energy_hessian(z1):
    theta = z1.default_parameters()
    xi, _ = state(1, z1.dof)
    B = z1.mass_matrix(theta, xi)
    assert np.all(np.linalg.eigvalsh(B) > 0)
    T = lambda v: z1.energy(theta, xi, v)[0]
    e = np.eye(z1.dof)
    # T = v^T B v / 2 is quadratic in v: polarisation gives B exactly.
    polar = np.array([[T(e[i] + e[j]) - T(e[i]) - T(e[j]) for j in range(z1.dof)] for i in range(z1.dof)])
    np.testing.assert_allclose(polar, B, rtol=0, atol=1e-12 * abs(B).max())


def test_gravity_is_the_potential_gradient(z1):
    theta = z1.default_parameters()
    xi, _ = state(2, z1.dof)
    U = lambda x: z1.energy(theta, x, np.zeros(z1.dof))[1]
    h = 1e-6
    numeric = np.array([(U(xi + h * d) - U(xi - h * d)) / (2 * h) for d in np.eye(z1.dof)])
    g = z1.gravity(theta, xi)
    np.testing.assert_allclose(g, numeric, rtol=0, atol=1e-6 * abs(g).max())
    # The weight of the whole system along z.
    masses = theta[[i for i, name in enumerate(z1.parameter_names) if name.endswith(".m")]]
    assert len(masses) == 1 + 6 + 1  # the body, six links, the payload
    assert g[2] == pytest.approx(9.81 * masses.sum(), rel=1e-12)


def test_forward_dynamics_inverts_the_model(z1):
    theta = z1.default_parameters()
    xi, xi_dot = state(3, z1.dof)
    u_bar = z1.bias(theta, xi, xi_dot) + 0.3
    a = z1.forward_dynamics(theta, xi, xi_dot, u_bar)
    np.testing.assert_allclose(z1.mass_matrix(theta, xi) @ a + z1.bias(theta, xi, xi_dot), u_bar,
                               atol=1e-9)


def test_float_kernels_follow_the_double_ones(z1):
    theta = z1.default_parameters()
    xi, _ = state(4, z1.dof)
    B = z1.mass_matrix(theta, xi)
    B_f = z1.mass_matrix_f(theta.astype(np.float32), xi.astype(np.float32))
    assert B_f.dtype == np.float32
    np.testing.assert_allclose(B_f, B, rtol=0, atol=1e-5 * abs(B).max())
    with pytest.raises(ValueError, match="expected a float32 array of shape"):
        z1.mass_matrix_f(theta, xi)


def test_generator_errors_are_value_errors(ars_module, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nbody: {mass: -1}\n")
    with pytest.raises(ValueError, match="bad.yaml"):
        ars_module.generate(bad, tmp_path / "out")
    assert not (tmp_path / "out").exists()
