"""The reference model's kernels from Python against the same kernels called from C++, the
manifest's shapes and docs, and the errors of bad input."""

import json
import subprocess
import threading

import numpy as np
import pytest


def test_every_manifest_entry_point_is_a_kernel(reference):
    symbols = [e["symbol"] for e in reference.manifest["entry_points"]]
    assert len(symbols) >= 16
    assert sorted(k.symbol for k in reference.kernels.values()) == sorted(symbols)
    for e in reference.manifest["entry_points"]:
        kernel = reference.kernels[e["symbol"][len("ars_reference_"):]]
        assert e["doc"] in kernel.__doc__
        assert [o[0] for o in kernel.outputs] == [a["name"] for a in e["args"] if a["direction"] == "out"]
    info = reference.kernels["mass_matrix"]
    assert info.inputs == [("theta", 62, 1), ("xi", 11, 1)]
    assert info.outputs == [("B", 11, 11)]
    # The callable's docstring: the signature with the manifest's shapes, then its doc.
    assert reference.mass_matrix.__doc__.startswith("ars_reference_mass_matrix(theta: (62,), xi: (11,)) -> B: (11, 11)")
    assert info.doc in reference.mass_matrix.__doc__


def test_kernels_equal_the_cpp_results(reference, kernel_results):
    theta = np.array(kernel_results["theta"])
    assert reference.parameter_index("payload.m") == 60 and theta[60] == 0.15
    default = reference.default_parameters()
    assert np.array_equal(np.delete(default, 60), np.delete(theta, 60))
    for case in kernel_results["cases"]:
        xi, xi_dot, u_bar = (np.array(case[k]) for k in ("xi", "xi_dot", "u_bar"))
        got = {
            "mass_matrix": reference.mass_matrix(theta, xi),
            "coriolis": reference.coriolis(theta, xi, xi_dot),
            "coriolis_matrix": reference.coriolis_matrix(theta, xi, xi_dot),
            "gravity": reference.gravity(theta, xi),
            "bias": reference.bias(theta, xi, xi_dot),
            "energy": reference.energy(theta, xi, xi_dot),
            "forward_dynamics": reference.forward_dynamics(theta, xi, xi_dot, u_bar),
            "body_rotation": reference.body_rotation(xi),
            "part_points_camera": reference.part_points_camera(xi),
            "part_jacobian_camera": reference.part_jacobian_camera(xi),
            "euler_rate_matrix": reference.euler_rate_matrix(xi),
            "euler_rate_matrix_dot": reference.euler_rate_matrix_dot(xi, xi_dot),
        }
        got["ee_pose.p_WE"], got["ee_pose.R_WE"] = reference.ee_pose(xi)
        got["camera_pose.p_WS"], got["camera_pose.R_WS"] = reference.camera_pose(xi)
        assert case["forward_dynamics_status"] == 0
        for name, value in got.items():
            expected = np.array(case[name])
            # Matrices come back as (rows, cols), the C arrays are column-major.
            flat = value.flatten(order="F")
            assert flat.shape == expected.shape, name
            np.testing.assert_allclose(flat, expected, rtol=0, atol=1e-14 * max(1, abs(expected).max()),
                                       err_msg=name)
        # B[i, j] indexes as in the paper: symmetric, and B xi_ddot + h = u_bar.
        B = got["mass_matrix"]
        assert B.shape == (11, 11) and np.allclose(B, B.T, rtol=0, atol=1e-14)
        np.testing.assert_allclose(B @ got["forward_dynamics"] + got["bias"], u_bar, atol=1e-10)


def test_inputs_in_other_layouts_give_the_same_results(reference, kernel_results):
    theta = np.array(kernel_results["theta"])
    xi = np.array(kernel_results["cases"][0]["xi"])
    B = reference.mass_matrix(theta, xi)
    strided = np.zeros((11, 2))
    strided[:, 0] = xi
    assert np.array_equal(reference.mass_matrix(theta, strided[:, 0]), B)   # not contiguous
    assert np.array_equal(reference.mass_matrix(theta, xi.reshape(11, 1)), B)  # a column
    assert np.array_equal(reference.mass_matrix(list(theta), list(xi)), B)   # lists


@pytest.mark.parametrize("bad, message", [
    (np.zeros(10), r"ars_reference_mass_matrix: xi: expected shape \(11,\), found \(10,\)"),
    (np.zeros((11, 2)), r"xi: expected shape \(11,\), found \(11, 2\)"),
    (np.zeros(11, dtype=np.float32), r"xi: expected a float64 array of shape \(11,\), found dtype float32"),
    (np.zeros(11, dtype=np.int64), r"xi: expected a float64 array of shape \(11,\), found dtype int64"),
    (np.array([0.0] * 4 + [np.nan] + [0.0] * 6), r"xi: expected finite values, found nan at index 4"),
    (np.array([np.inf] + [0.0] * 10), r"xi: expected finite values, found inf at index 0"),
    ("xi", r"xi: expected a float64 array of shape \(11,\), found str"),
])
def test_bad_inputs_are_value_errors(reference, bad, message):
    theta = reference.default_parameters()
    with pytest.raises(ValueError, match=message):
        reference.mass_matrix(theta, bad)


def test_argument_count_and_failed_status(reference):
    theta = reference.default_parameters()
    with pytest.raises(ValueError, match=r"expected 2 arguments \(theta, xi\), found 1"):
        reference.mass_matrix(theta)
    # Negative masses: B is not positive definite, forward_dynamics returns 1.
    with pytest.raises(RuntimeError, match="ars_reference_forward_dynamics returned 1"):
        reference.forward_dynamics(-theta, np.zeros(11), np.zeros(11), np.zeros(11))


def test_missing_library_and_manifest(ars_module, tmp_path, reference):
    with pytest.raises(ValueError, match="expected one manifest NAME.json in the folder, found 0"):
        ars_module.load(tmp_path)
    with pytest.raises(ValueError, match="libars_model_reference.so: expected a shared library"):
        ars_module.load(reference.library_path.parent / "reference.json", tmp_path / "libars_model_reference.so")


def test_kernels_run_in_threads(reference):
    # Each thread's results equal the serial ones (the kernels are reentrant; the GIL is
    # released during the call).
    theta = reference.default_parameters()
    rng = np.random.default_rng(7)
    states = [rng.uniform(-1, 1, 11) for _ in range(64)]
    serial = [reference.mass_matrix(theta, x) for x in states]
    out = [None] * len(states)

    def work(k):
        for i in range(k, len(states), 4):
            out[i] = reference.mass_matrix(theta, states[i])

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(np.array_equal(a, b) for a, b in zip(out, serial))


def test_kernel_calls_release_the_gil(ars_module, tmp_path):
    # A model of one entry point that reports whether its caller holds the GIL: a manifest and
    # a library as a generator would write them (every entry point the manifest lists becomes
    # a function, whatever its name and shapes).
    (tmp_path / "probe.c").write_text(
        "int PyGILState_Check(void);\n"
        "void ars_probe_gil_held(const double* x, double* held) { held[0] = x[0] + PyGILState_Check(); }\n")
    subprocess.run(["cc", "-shared", "-fPIC", tmp_path / "probe.c", "-o", tmp_path / "libars_model_probe.so"],
                   check=True)
    (tmp_path / "probe.json").write_text(json.dumps({
        "name": "probe", "dof": 1, "num_joints": 0, "parameters": [],
        "entry_points": [{"symbol": "ars_probe_gil_held", "scalar": "double", "returns": "void",
                          "args": [{"name": "x", "direction": "in", "shape": [1, 1]},
                                   {"name": "held", "direction": "out", "shape": [1, 1]}],
                          "doc": "x + 1 when the GIL is held."}]}))
    probe = ars_module.load(tmp_path)
    assert "x + 1 when the GIL is held." in probe.gil_held.__doc__
    assert probe.gil_held(np.array([0.0]))[0] == 0.0  # called without the GIL


def test_inverse_dynamics_regressor_and_base_parameters(reference, kernel_results):
    # tau against B xi_ddot + h from the mass-matrix and bias kernels; Y theta = tau at the
    # results' parameters (payload 0.15 kg, not the defaults); Y_b theta_b = tau.
    theta = np.array(kernel_results["theta"])
    r = reference.manifest["num_base_params"]
    assert [b["index"] for b in reference.manifest["base_parameters"]] == list(range(r))
    assert 0 < r < reference.num_params
    rng = np.random.default_rng(14)
    for case in kernel_results["cases"]:
        xi, xi_dot = np.array(case["xi"]), np.array(case["xi_dot"])
        xi_ddot = rng.uniform(-3, 3, reference.dof)
        tau = reference.inverse_dynamics(theta, xi, xi_dot, xi_ddot)
        expected = reference.mass_matrix(theta, xi) @ xi_ddot + reference.bias(theta, xi, xi_dot)
        scale = max(1, abs(expected).max())
        np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-12 * scale)
        Y = reference.regressor(theta, xi, xi_dot, xi_ddot)
        assert Y.shape == (reference.dof, reference.num_params)
        np.testing.assert_allclose(Y @ theta, tau, rtol=0, atol=1e-12 * scale)
        Y_b = reference.base_regressor(theta, xi, xi_dot, xi_ddot)
        theta_b = reference.base_parameters(theta)
        assert Y_b.shape == (reference.dof, r) and theta_b.shape == (r,)
        np.testing.assert_allclose(Y_b @ theta_b, tau, rtol=0, atol=1e-10 * scale)


def test_step_derivatives_against_central_differences(reference, kernel_results):
    theta = np.array(kernel_results["theta"])
    case = kernel_results["cases"][0]
    xi, xi_dot = np.array(case["xi"]), np.array(case["xi_dot"])
    n = reference.dof
    # u_bar of a moderate acceleration.
    u = reference.inverse_dynamics(theta, xi, xi_dot, np.linspace(-1, 1, n))
    dt = np.array([1e-3])

    def step(x, u):
        return np.concatenate(reference.step(theta, x[:n], x[n:], u, dt))

    x = np.concatenate([xi, xi_dot])
    xi_next, xi_dot_next, A, B_u = reference.step_derivatives(theta, xi, xi_dot, u, dt)
    np.testing.assert_array_equal(np.concatenate([xi_next, xi_dot_next]), step(x, u))
    assert A.shape == (2 * n, 2 * n) and B_u.shape == (2 * n, n)
    h = 1e-5
    A_num = np.column_stack([(step(x + h * e, u) - step(x - h * e, u)) / (2 * h) for e in np.eye(2 * n)])
    B_num = np.column_stack([(step(x, u + h * e) - step(x, u - h * e)) / (2 * h) for e in np.eye(n)])
    # A - I and B_u are of order dt; second-order differences are good to ~1e-7 of them.
    np.testing.assert_allclose(A, A_num, rtol=0, atol=1e-6 * abs(A_num - np.eye(2 * n)).max())
    np.testing.assert_allclose(B_u, B_num, rtol=0, atol=1e-6 * abs(B_num).max())
    # Negative masses: B is not positive definite, the step fails as forward dynamics does.
    with pytest.raises(RuntimeError, match="ars_reference_step_derivatives returned 1"):
        reference.step_derivatives(-theta, xi, xi_dot, u, dt)
