"""The model registry and a variant's kernels through NumPy."""

import numpy as np
import pytest

import bipedlqr
from conftest import REPOSITORY


@pytest.fixture(scope="module")
def model():
    return bipedlqr.load(model="leines2010")


@pytest.fixture(scope="module")
def full(model):
    return model.variant("right_ssp")


def random_state(variant, seed=1):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-0.6, 0.6, variant.num_q), rng.uniform(-2, 2, variant.num_q),
            rng.uniform(-20, 20, variant.num_u))


def test_registry_lists_the_compiled_models(model):
    names = bipedlqr.models()
    assert "leines2010" in names and "five-link-walker" in names
    assert model.name == "leines2010"
    assert bipedlqr.load().name == "leines2010"  # the default
    variants = [v.name for v in model.variants]
    assert "right_ssp" in variants and "left_ssp" in variants
    assert any(v.kind == "free" for v in model.variants) and any(v.kind == "locked" for v in model.variants)
    assert set(model.torque_limits) <= set(model.joint_names)


def test_unknown_names_raise_value_error(model):
    with pytest.raises(ValueError, match="unknown model 'no-such-model'"):
        bipedlqr.load(model="no-such-model")
    with pytest.raises(ValueError, match="has no variant 'right_sspx'"):
        model.variant("right_sspx")
    with pytest.raises(ValueError, match="one of model, model_file and model_lib"):
        bipedlqr.load(model="leines2010", model_lib="x.so")


def test_kernel_shapes(full):
    q, qd, u = random_state(full)
    n, m = full.num_q, full.num_u
    assert full.mass_matrix(q).shape == (n, n)
    assert full.mass_matrix_partials(q).shape == (n, n, n)
    assert full.coriolis_matrix(q, qd).shape == (n, n)
    assert full.gravity(q).shape == (n,)
    assert full.bias(q, qd).shape == (n,)
    assert full.forward_dynamics(q, qd, u).shape == (n,)
    A, B = full.dynamics_jacobian(q, qd, u)
    assert A.shape == (2 * n, 2 * n) and B.shape == (2 * n, m)
    assert isinstance(full.kinetic_energy(q, qd), float)
    assert full.joint_positions(q).shape == (len(full.point_names), 2)
    assert full.link_endpoints(q).shape == (len(full.link_names), 4)
    assert full.center_of_mass(q).shape == (2,)
    assert full.swing_foot_jacobian(q).shape == (2, n)
    assert full.total_mass() > 0


def test_dynamics_are_consistent(full):
    q, qd, u = random_state(full)
    D = full.mass_matrix(q)
    assert np.allclose(D, D.T, rtol=0, atol=1e-13) and np.all(np.linalg.eigvalsh(D) > 0)
    qdd = full.forward_dynamics(q, qd, u)
    tau = full.inverse_dynamics(q, qd, qdd)
    # The torque that produces qdd is u on the actuated coordinates (every one, in a full variant).
    assert np.allclose(tau[full.input_coordinates], u, rtol=1e-11, atol=1e-10)
    assert np.allclose(full.bias(q, qd), full.coriolis_matrix(q, qd) @ qd + full.gravity(q), atol=1e-11)
    # Kinetic energy ½ qdᵀ D qd.
    assert full.kinetic_energy(q, qd) == pytest.approx(0.5 * qd @ D @ qd, rel=1e-12)


def test_jacobian_matches_central_differences(full):
    q, qd, u = random_state(full, seed=4)
    A, B = full.dynamics_jacobian(q, qd, u)
    n = full.num_q
    x = np.concatenate([q, qd])

    def f(x, u):
        return np.concatenate([x[n:], full.forward_dynamics(x[:n], x[n:], u)])

    h = 1e-6
    A_fd = np.column_stack([(f(x + h * e, u) - f(x - h * e, u)) / (2 * h) for e in np.eye(2 * n)])
    B_fd = np.column_stack([(f(x, u + h * e) - f(x, u - h * e)) / (2 * h) for e in np.eye(full.num_u)])
    assert np.allclose(A, A_fd, rtol=1e-6, atol=1e-6)
    assert np.allclose(B, B_fd, rtol=1e-6, atol=1e-6)


def test_a_batch_equals_one_call_per_row(full):
    rng = np.random.default_rng(7)
    Q = rng.uniform(-0.5, 0.5, (300, full.num_q))
    QD = rng.uniform(-1, 1, (300, full.num_q))
    U = rng.uniform(-10, 10, (300, full.num_u))
    batch = full.forward_dynamics(Q, QD, U)
    assert batch.shape == (300, full.num_q)
    for i in (0, 150, 299):
        assert np.array_equal(batch[i], full.forward_dynamics(Q[i], QD[i], U[i]))
    energies = full.kinetic_energy(Q, QD)
    assert energies.shape == (300,) and energies[5] == full.kinetic_energy(Q[5], QD[5])
    A, B = full.dynamics_jacobian(Q[:3], QD[:3], U[:3])
    assert A.shape == (3, 2 * full.num_q, 2 * full.num_q) and B.shape == (3, 2 * full.num_q, full.num_u)


def test_layouts_and_dtypes_give_the_same_answer(full):
    rng = np.random.default_rng(3)
    Q = rng.uniform(-0.5, 0.5, (4, full.num_q))
    reference = full.mass_matrix(Q)
    fortran = np.asfortranarray(Q)
    assert not fortran.flags.c_contiguous
    assert np.array_equal(full.mass_matrix(fortran), reference)
    strided = np.zeros((4, 2 * full.num_q))
    strided[:, ::2] = Q
    assert np.array_equal(full.mass_matrix(strided[:, ::2]), reference)
    assert np.array_equal(full.mass_matrix(Q.astype(np.float32).astype(np.float64)),
                          full.mass_matrix(Q.astype(np.float32)))
    assert np.array_equal(full.gravity([0, 0, 0, 0, 0]), full.gravity(np.zeros(5)))
    assert np.array_equal(full.gravity(np.zeros(5, dtype=int)), full.gravity(np.zeros(5)))


def test_bad_arrays_raise_value_error(full, model):
    q, qd, u = random_state(full)
    with pytest.raises(ValueError, match=r"q has shape \(4,\), not \(5,\)"):
        full.mass_matrix(q[:4])
    with pytest.raises(ValueError, match="u has shape"):
        full.forward_dynamics(q, qd, u[:2])
    with pytest.raises(ValueError, match="qd is a batch of 3 but q is one sample"):
        full.coriolis_matrix(q, np.tile(qd, (3, 1)))
    with pytest.raises(ValueError, match="q is complex"):
        full.gravity(q + 1j)
    with pytest.raises(ValueError, match="u is complex"):
        full.forward_dynamics(q, qd, [1j] * 5)
    with pytest.raises(ValueError, match="not an array of numbers"):
        full.gravity(["a"] * 5)
    with pytest.raises(ValueError, match="takes no parameters"):
        full.gravity(q, p=[1.0])
    locked = next(v for v in model.variants if v.kind == "locked")
    assert locked.num_p >= 1
    with pytest.raises(ValueError, match=r"takes 1 parameter\(s\)"):
        locked.gravity(np.zeros(locked.num_q))
    assert locked.gravity(np.zeros(locked.num_q), p=[0.1]).shape == (locked.num_q,)
    # One parameter, the lock angle, may be a number.
    assert np.array_equal(locked.gravity(np.zeros(locked.num_q), p=0.1), locked.gravity(np.zeros(locked.num_q), p=[0.1]))
    with pytest.raises(ValueError, match="only free variants"):
        full.reduced_model(q, qd)


def test_reduced_model_of_a_free_variant(model):
    free = model.variant("right_ssp_free_left_knee")
    q = np.full(free.num_q, 0.1)
    qd = np.full(free.num_q, 0.2)
    Dbar, bbar, dDbar, dq, dqd = free.reduced_model(q, qd)
    a = free.num_u
    assert Dbar.shape == (a, a) and bbar.shape == (a,) and dDbar.shape == (a, a, a)
    assert np.allclose(Dbar, Dbar.T, atol=1e-12) and np.all(np.linalg.eigvalsh(Dbar) > 0)


def test_a_link_table_of_ones_own(tmp_path, monkeypatch):
    """load(model_file=...) builds the table into a cached model library (the command line's
    --model-file) and registers it: its kernels equal the compiled model's of the same table."""
    compiled = bipedlqr.load(model="five-link-walker").variant("right_ssp")
    table = (REPOSITORY / "models" / "five-link-walker.toml").read_text()
    assert 'name = "five-link-walker"' in table
    path = tmp_path / "py-walker.toml"
    path.write_text(table.replace('name = "five-link-walker"', 'name = "py-walker"', 1))
    monkeypatch.setenv("BIPEDLQR_CACHE_DIR", str(tmp_path / "cache"))
    model = bipedlqr.load(model_file=str(path))
    assert model.name == "py-walker" and "py-walker" in bipedlqr.models()
    assert bipedlqr.load(model="py-walker").name == "py-walker"
    ours = model.variant("right_ssp")
    q, qd, u = random_state(ours, seed=11)
    assert np.array_equal(ours.forward_dynamics(q, qd, u), compiled.forward_dynamics(q, qd, u))
    assert np.array_equal(ours.mass_matrix(q), compiled.mass_matrix(q))
    assert any((tmp_path / "cache").rglob("model.so"))
    with pytest.raises(ValueError, match="--model-file"):
        bipedlqr.load(model_file=str(tmp_path / "missing.toml"))
