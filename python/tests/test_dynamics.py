"""fxt.Model: the compiled dynamics against `verify dynamics --json`, batches against single
states, parameters, and bad input."""
import numpy as np
import pytest

import fxt

MODEL = "paper_robot"


def bits(a):
    """The IEEE-754 bit patterns of `a` (so that -0.0 and 0.0, or two NaNs, are told apart)."""
    return np.asarray(a, dtype=np.float64).view(np.uint64)


def assert_bits_equal(a, b, what):
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    assert a.shape == b.shape, f"{what}: shape {a.shape} vs {b.shape}"
    assert np.array_equal(bits(a), bits(b)), f"{what}:\n{a}\nvs\n{b}"


def held_out_states(n, seed):
    """`n` states (q, qd) the implementation was not tuned on: uniform in [-3, 3] and [-2, 2]."""
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-3, 3, 3), rng.uniform(-2, 2, 3)) for _ in range(n)]


def csv(v):
    return ",".join(repr(float(x)) for x in v)


def test_models_lists_the_compiled_models():
    assert MODEL in fxt.models()


def test_model_describes_itself(cli):
    m = fxt.Model(MODEL)
    ref = cli.json("dynamics", "--model", MODEL)
    assert m.name == MODEL
    assert m.dof == ref["dof"] == 3
    assert m.coordinates == ref["coordinates"]
    assert m.specialized and m.free_floating
    params = m.params
    assert params["link1_mass"] == 4.0 and params["base_izz"] == 16.67
    cert = cli.json("certify", "--gains", "verify/gains/synthesized_3s.toml", "--samples", "1", "--out", "/dev/null")
    assert m.source_sha256 == cert["model_sha256"], "the wheel and the CLI were built from different model files"


def test_h_at_zero_is_the_cli_check_value(cli):
    ref = cli.json("dynamics", "--model", MODEL)
    h = fxt.Model(MODEL).mass_matrix([0, 0, 0])
    assert_bits_equal(h, ref["H"], "H(0)")
    assert h.shape == (3, 3) and h.dtype == np.float64


def test_dynamics_equal_the_cli_bit_for_bit_at_held_out_states(cli):
    m = fxt.Model(MODEL)
    for q, qd in held_out_states(6, seed=20240613):
        ref = cli.json("dynamics", "--model", MODEL, "--q", csv(q), "--qd", csv(qd))
        h, c = m.mass_and_coriolis(q, qd)
        assert_bits_equal(h, ref["H"], f"H (fused) at q={q}")
        assert_bits_equal(c, ref["C"], f"C (fused) at q={q}, qd={qd}")
        assert_bits_equal(m.gravity_torque(q), ref["g"], f"g at q={q}")
        # The separate functions are other code paths: equal to rounding.
        np.testing.assert_allclose(m.mass_matrix(q), ref["H"], rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(m.coriolis_matrix(q, qd), ref["C"], rtol=1e-12, atol=1e-12)


def test_parametrised_model_agrees_with_the_cli_parametric_variant(cli):
    """Overriding a parameter with its own value keeps `Specialized`; a real change runs the
    parametrised code, which at the URDF's numbers is `verify dynamics --parametric`."""
    assert fxt.Model(MODEL, params={"link1_mass": 4.0}).specialized
    q, qd = held_out_states(1, seed=7)[0]
    ref = cli.json("dynamics", "--model", MODEL, "--parametric", "--q", csv(q), "--qd", csv(qd))
    spec = fxt.Model(MODEL)
    np.testing.assert_allclose(spec.mass_and_coriolis(q, qd)[0], ref["H"], rtol=1e-13, atol=1e-13)
    # A heavier link 2 changes H; the change is linear in the mass, so two steps agree.
    m1 = fxt.Model(MODEL, params={"link2_mass": 4.0})
    m2 = fxt.Model(MODEL, params={"link2_mass": 5.0})
    assert not m1.specialized and m1.params["link2_mass"] == 4.0
    h0 = np.asarray(ref["H"])
    h1, h2 = m1.mass_matrix(q), m2.mass_matrix(q)
    assert np.max(np.abs(h1 - h0)) > 1e-3
    # The reduced H of a free-floating base is not linear in a link mass (the total mass
    # is in a denominator), so compare against the parametric model scaled as a whole.
    inertial = ("_mass", "_ixx", "_ixy", "_ixz", "_iyy", "_iyz", "_izz")
    doubled = {k: 2 * v for k, v in spec.params.items() if k.endswith(inertial)}
    np.testing.assert_allclose(fxt.Model(MODEL, params=doubled).mass_matrix(q), 2 * h0, rtol=1e-13)
    assert not np.allclose(h1, h2)


def test_batch_equals_per_state_exactly():
    m = fxt.Model(MODEL)
    rng = np.random.default_rng(11)
    k = 257
    q, qd, qdd, tau = (rng.uniform(-2, 2, (k, 3)) for _ in range(4))
    batch = {
        "H": m.mass_matrix(q),
        "C": m.coriolis_matrix(q, qd),
        "g": m.gravity_torque(q),
        "tau": m.inverse_dynamics(q, qd, qdd),
        "qdd": m.forward_dynamics(q, qd, tau),
        "Hf": m.mass_and_coriolis(q, qd)[0],
        "Cf": m.mass_and_coriolis(q, qd)[1],
        "Hb": m.mass_and_bias(q, qd)[0],
        "b": m.mass_and_bias(q, qd)[1],
        "w": m.base_twist(q, qd)[0],
        "v": m.base_twist(q, qd)[1],
    }
    assert batch["H"].shape == (k, 3, 3) and batch["tau"].shape == (k, 3) and batch["w"].shape == (k, 3)
    for i in range(k):
        single = {
            "H": m.mass_matrix(q[i]),
            "C": m.coriolis_matrix(q[i], qd[i]),
            "g": m.gravity_torque(q[i]),
            "tau": m.inverse_dynamics(q[i], qd[i], qdd[i]),
            "qdd": m.forward_dynamics(q[i], qd[i], tau[i]),
            "Hf": m.mass_and_coriolis(q[i], qd[i])[0],
            "Cf": m.mass_and_coriolis(q[i], qd[i])[1],
            "Hb": m.mass_and_bias(q[i], qd[i])[0],
            "b": m.mass_and_bias(q[i], qd[i])[1],
            "w": m.base_twist(q[i], qd[i])[0],
            "v": m.base_twist(q[i], qd[i])[1],
        }
        for key, v in single.items():
            assert_bits_equal(batch[key][i], v, f"{key}, state {i}")


def test_mass_and_bias_equals_mass_matrix_and_inverse_dynamics_at_zero_acceleration():
    m = fxt.Model(MODEL)
    rng = np.random.default_rng(18)
    q, qd = (rng.uniform(-2, 2, (64, 3)) for _ in range(2))
    h, b = m.mass_and_bias(q, qd)
    assert h.shape == (64, 3, 3) and b.shape == (64, 3)
    np.testing.assert_allclose(h, m.mass_matrix(q), rtol=1e-12, atol=1e-12)
    bias = m.inverse_dynamics(q, qd, np.zeros_like(q))
    np.testing.assert_allclose(b, bias, rtol=1e-12, atol=1e-12 * np.max(np.abs(bias)))


def test_non_contiguous_and_integer_input_reads_the_same_values():
    m = fxt.Model(MODEL)
    q = np.random.default_rng(3).uniform(-1, 1, (6, 3))
    fortran = np.asfortranarray(q)
    strided = np.repeat(q, 2, axis=0)[::2]
    assert_bits_equal(m.mass_matrix(fortran), m.mass_matrix(q), "Fortran order")
    assert_bits_equal(m.mass_matrix(strided), m.mass_matrix(q), "strided")
    assert_bits_equal(m.mass_matrix([1, 0, -1]), m.mass_matrix(np.array([1.0, 0.0, -1.0])), "ints")
    assert m.mass_matrix(np.zeros((0, 3))).shape == (0, 3, 3)


def test_inverse_and_forward_dynamics_are_inverse_of_each_other():
    m = fxt.Model(MODEL)
    rng = np.random.default_rng(5)
    q, qd, tau = (rng.uniform(-2, 2, (50, 3)) for _ in range(3))
    qdd = m.forward_dynamics(q, qd, tau)
    np.testing.assert_allclose(m.inverse_dynamics(q, qd, qdd), tau, rtol=1e-10, atol=1e-10)
    # and both are H q̈ + C q̇ + g = τ
    h, c, g = m.mass_matrix(q), m.coriolis_matrix(q, qd), m.gravity_torque(q)
    lhs = np.einsum("kij,kj->ki", h, qdd) + np.einsum("kij,kj->ki", c, qd) + g
    np.testing.assert_allclose(lhs, tau, rtol=1e-10, atol=1e-10)


def centre_of_mass(params, q):
    """Centre of mass of the paper robot in base-frame components (its URDF: joints about
    z, joint 1 at (joint1_origin_x, 0), link frames along x, base COM at the origin)."""
    m0, m1, m2 = params["base_mass"], params["link1_mass"], params["link2_mass"]
    a1, a2 = q[1], q[1] + q[2]
    u1, u2 = np.array([np.cos(a1), np.sin(a1)]), np.array([np.cos(a2), np.sin(a2)])
    o1 = np.array([params["joint1_origin_x"], 0.0])
    c1 = o1 + params["link1_com_x"] * u1
    o2 = o1 + params["joint2_origin_x"] * u1
    c2 = o2 + params["link2_com_x"] * u2
    return (m1 * c1 + m2 * c2) / (m0 + m1 + m2)


def test_base_twist_is_the_zero_momentum_motion_of_the_planar_robot():
    """θ0 is a coordinate, so ω0 = (0, 0, q̇0); v0 keeps the centre of mass at rest:
    v0 + ω0 × p_c + ṗ_c = 0 in base-frame components (ṗ_c by central differences)."""
    m = fxt.Model(MODEL)
    p = m.params
    for q, qd in held_out_states(5, seed=9):
        w, v = m.base_twist(q, qd)
        assert_bits_equal(w, [0.0, 0.0, qd[0]], "ω0")
        assert v[2] == 0.0
        h = 1e-6
        pc = centre_of_mass(p, q)
        pc_dot = (centre_of_mass(p, q + h * qd) - centre_of_mass(p, q - h * qd)) / (2 * h)
        w_cross_pc = w[2] * np.array([-pc[1], pc[0]])
        np.testing.assert_allclose(v[:2] + w_cross_pc + pc_dot, 0.0, atol=1e-8)


def test_base_twist_of_a_fixed_base_model_is_an_error():
    fixed = [fxt.Model(n) for n in fxt.models() if not fxt.Model(n).free_floating]
    if not fixed:
        pytest.skip("no fixed-base model compiled in (build with FXT_MODEL_DIR to add one)")
    for m in fixed:
        with pytest.raises(ValueError, match="fixed base"):
            m.base_twist(np.zeros(m.dof), np.zeros(m.dof))


def test_gil_is_released_during_a_batch():
    """Two threads evaluating large batches concurrently finish with the same results as
    one thread would (the call releases the GIL; nothing is shared between calls)."""
    import threading

    m = fxt.Model(MODEL)
    q = np.random.default_rng(1).uniform(-1, 1, (20000, 3))
    want = m.mass_matrix(q)
    out = [None, None]

    def work(i):
        out[i] = m.mass_matrix(q)

    ts = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    for o in out:
        assert_bits_equal(o, want, "threaded batch")


# ----------------------------------------------------------------------------------------
# Bad input: a ValueError with a message naming the argument, never a crash.
# ----------------------------------------------------------------------------------------


def test_unknown_model_has_the_cli_message(cli):
    msg = cli.error("dynamics", "--model", "no_such_robot")
    with pytest.raises(ValueError) as e:
        fxt.Model("no_such_robot")
    assert str(e.value) == msg
    assert "paper_robot" in msg


def test_unknown_param_names_the_key_and_the_valid_ones():
    with pytest.raises(ValueError) as e:
        fxt.Model(MODEL, params={"link1_mas": 4.0})
    msg = str(e.value)
    assert "link1_mas" in msg and "link1_mass" in msg and "base_izz" in msg


@pytest.mark.parametrize(
    "params, needle",
    [
        ({"link1_mass": float("nan")}, "finite"),
        ({"link1_mass": "heavy"}, "number"),
        ({1: 2.0}, "str"),
        ({"link1_com_x": 1e200}, "link1_com_x` = 1e200 is outside its range"),
        ({"link1_mass": -1.0}, "outside its range"),
    ],
)
def test_bad_param_values_raise(params, needle):
    with pytest.raises(ValueError, match=needle):
        fxt.Model(MODEL, params=params)


@pytest.mark.parametrize(
    "q, needle",
    [
        ([0, 0], r"q has shape \(2,\)"),
        (np.zeros((4, 2)), r"q has shape \(4, 2\)"),
        (np.zeros((2, 3, 3)), r"q has shape \(2, 3, 3\)"),
        (0.5, r"q has shape \(\)"),
        ([0, float("nan"), 0], r"q\[1\] = NaN"),
        ([[0, 0, 0], [0, 0, float("inf")]], r"q\[1, 2\] = inf"),
        (["a", "b", "c"], "expected an array of numbers"),
        (None, "expected an array of numbers"),
    ],
)
def test_bad_states_raise_value_error(q, needle):
    m = fxt.Model(MODEL)
    with pytest.raises(ValueError, match=needle):
        m.mass_matrix(q)


def test_mismatched_shapes_raise():
    m = fxt.Model(MODEL)
    with pytest.raises(ValueError, match=r"qd has shape \(2, 3\) but q has shape \(3,\)"):
        m.coriolis_matrix([0, 0, 0], np.zeros((2, 3)))
    with pytest.raises(ValueError, match="qdd has shape"):
        m.inverse_dynamics(np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((3, 3)))


def test_singular_inertia_raises_and_names_the_state():
    inertial = ("_mass", "_ixx", "_ixy", "_ixz", "_iyy", "_iyz", "_izz")
    base = fxt.Model(MODEL).params
    massless_link2 = {k: 0.0 for k in base if k.startswith("link2") and k.endswith(inertial)}
    m = fxt.Model(MODEL, params=massless_link2)
    with pytest.raises(ValueError, match="not positive definite"):
        m.forward_dynamics([0, 0, 0], [0, 0, 0], [1, 1, 1])
    states = np.zeros((3, 3))
    with pytest.raises(ValueError, match="state 0: inertia matrix is not positive definite"):
        m.forward_dynamics(states, states, states)
