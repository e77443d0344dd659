"""fxt.simulate / check / certify / synthesize against the `verify` CLI's `--json` output for
the same inputs (equal as parsed JSON, i.e. bit for bit), and their errors against the
messages the CLI prints after `error: `."""
import copy
import json

import numpy as np
import pytest

import fxt

MODEL = "paper_robot"
TABLE2 = "verify/gains/paper_table2.toml"
SYNTH = "verify/gains/synthesized_3s.toml"
CASE1 = "verify/scenarios/case1.toml"

try:
    import tomllib
except ImportError:  # Python < 3.11
    tomllib = None
needs_tomllib = pytest.mark.skipif(tomllib is None, reason="tomllib (Python >= 3.11) reads the TOML files into dicts")


def without(d, *paths):
    """A deep copy of `d` without the entries at the dotted `paths`."""
    d = copy.deepcopy(d)
    for p in paths:
        *head, last = p.split(".")
        t = d
        for k in head:
            t = t[k]
        del t[last]
    return d


# ----------------------------------------------------------------------------------------
# check
# ----------------------------------------------------------------------------------------

CHECK_CASES = [
    (TABLE2, [], {}),
    (SYNTH, ["--budget", "3", "--accuracy", "1e-3"], {"budget": 3, "accuracy": 1e-3}),
    (
        TABLE2,
        ["--gamma0", "0.4", "--eta-s", "0.6", "--t-max", "5", "--t-rate-max", "2,3,4", "--accuracy", "2e-3,1e-3,5e-4"],
        {"gamma0": 0.4, "eta_s": 0.6, "t_max": 5, "t_rate_max": [2, 3, 4], "accuracy": np.array([2e-3, 1e-3, 5e-4])},
    ),
    (SYNTH, ["--set", "requirement.budget=2.5", "--torque-limit", "100,80,60"], {"overrides": {"requirement.budget": 2.5}, "torque_limit": [100, 80, 60]}),
    (SYNTH, ["--scenario", "verify/scenarios/case1_b1_in_bound.toml"], {"scenario": "verify/scenarios/case1_b1_in_bound.toml"}),
]


@pytest.mark.parametrize("gains, flags, kwargs", CHECK_CASES)
def test_check_equals_the_cli_json(cli, gains, flags, kwargs):
    want = cli.json("check", "--model", MODEL, "--gains", gains, *flags)
    got = fxt.check(MODEL, gains, **kwargs)
    assert got == want


@needs_tomllib
def test_check_with_a_gains_dict_equals_the_file(cli):
    with open(SYNTH, "rb") as f:
        gains = tomllib.load(f)
    want = cli.json("check", "--gains", SYNTH, "--budget", "3")
    got = fxt.check(MODEL, gains, budget=3.0)
    assert got["gains_file"] == "gains (dict)"
    assert without(got, "gains_file") == without(want, "gains_file")


@needs_tomllib
@pytest.mark.parametrize(
    "edit",
    [
        lambda g: g.pop("observer"),
        lambda g: g["surface"].update(K9=1.0),
        lambda g: g["surface"].pop("K1"),
        lambda g: g["observer"].update(mu=[1.0, 2.0]),
        lambda g: g["observer"].update(mu=float("nan")),
        lambda g: g["reaching"].update(L1="big"),
        lambda g: g.update(extra={"x": 1}),
    ],
    ids=["missing section", "unknown key", "missing key", "wrong length", "nan", "wrong type", "unknown section"],
)
def test_malformed_gains_dict_raises_the_cli_message(cli, tmp_path, edit):
    """The message for a bad dict is the CLI's for the same content in a file, with the
    file's name replaced by `gains (dict)`."""
    with open(TABLE2, "rb") as f:
        gains = tomllib.load(f)
    edit(gains)
    path = tmp_path / "bad.toml"
    path.write_text(to_toml(gains))
    msg = cli.error("check", "--gains", path)
    with pytest.raises(ValueError) as e:
        fxt.check(MODEL, gains)
    assert str(e.value) == msg.replace(str(path), "gains (dict)")


def to_toml(d):
    """A minimal TOML writer for gain dicts (sections of numbers, strings, lists, tables)."""

    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, float):
            return {float("inf"): "inf", float("-inf"): "-inf"}.get(v, "nan" if v != v else repr(v))
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(v)

    out = []
    for sec, body in d.items():
        out.append(f"[{sec}]")
        out += [f"{k} = {value(v)}" for k, v in body.items()]
    return "\n".join(out) + "\n"


@pytest.mark.parametrize(
    "gains, needle",
    [
        ({"observer": {"mu": None}}, r'gains\["observer"\]\["mu"\] = None: expected'),
        (42, "gains: expected a path"),
        ({"observer": {1: 2}}, "keys must be strings"),
    ],
)
def test_gains_that_are_not_toml_raise(gains, needle):
    with pytest.raises(ValueError, match=needle):
        fxt.check(MODEL, gains)


def test_check_errors_have_the_cli_messages(cli):
    cases = [
        (["check", "--model", "no_such_robot", "--gains", TABLE2], lambda: fxt.check("no_such_robot", TABLE2), ValueError),
        (["check", "--gains", "no/such/gains.toml"], lambda: fxt.check(MODEL, "no/such/gains.toml"), FileNotFoundError),
        (["check", "--gains", TABLE2, "--scenario", "no/such.toml"], lambda: fxt.check(MODEL, TABLE2, scenario="no/such.toml"), FileNotFoundError),
        (["check", "--gains", TABLE2, "--t-max", "1,2"], lambda: fxt.check(MODEL, TABLE2, t_max=[1, 2]), ValueError),
        (["check", "--gains", TABLE2, "--torque-limit", "1,2"], lambda: fxt.check(MODEL, TABLE2, torque_limit=[1, 2]), ValueError),
        (["check", "--gains", TABLE2, "--set", "requirement.accuracy=-1"], lambda: fxt.check(MODEL, TABLE2, overrides={"requirement": {"accuracy": -1}}), ValueError),
    ]
    for args, call, exc in cases:
        msg = cli.error(*args)
        with pytest.raises(exc) as e:
            call()
        assert str(e.value) == msg, args


def test_a_model_that_contradicts_the_scenario_raises(cli, tmp_path):
    other = tmp_path / "other.toml"
    other.write_text('model = "some_other_arm"\n')
    msg = cli.error("check", "--model", MODEL, "--gains", TABLE2, "--scenario", str(other))
    assert "contradicts" in msg
    with pytest.raises(ValueError) as e:
        fxt.check(MODEL, TABLE2, scenario=str(other))
    assert str(e.value) == msg
    with pytest.raises(ValueError, match='contradicts .* model = "some_other_arm"'):
        fxt.check(MODEL, TABLE2, scenario={"model": "some_other_arm"})


def test_check_options_are_validated():
    with pytest.raises(ValueError, match="gamma0 = 1.5"):
        fxt.check(MODEL, TABLE2, gamma0=1.5)
    with pytest.raises(ValueError, match="torque_limit"):
        fxt.check(MODEL, TABLE2, torque_limit="lots")
    with pytest.raises(TypeError):
        fxt.check(MODEL, TABLE2, budgett=3)


# ----------------------------------------------------------------------------------------
# certify
# ----------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "gains, flags, kwargs",
    [
        (SYNTH, ["--samples", "4", "--seed", "3"], {"samples": 4, "seed": 3}),
        (SYNTH, ["--samples", "3", "--seed", "11", "--dt", "2e-4", "--settled-dt", "0", "--shard", "1/2"], {"samples": 3, "seed": 11, "dt": 2e-4, "settled_dt": 0, "shard": "1/2"}),
        (TABLE2, ["--samples", "2", "--seed", "5", "--budget", "3", "--accuracy", "1e-3"], {"samples": 2, "seed": 5, "budget": 3, "accuracy": 1e-3}),
        # epsilon 0.5 at confidence 0.9 needs ceil(ln 0.1 / ln 0.5) = 4 random draws, 7 runs.
        (SYNTH, ["--epsilon", "0.5", "--confidence", "0.9", "--seed", "2"], {"epsilon": 0.5, "confidence": 0.9, "seed": 2}),
        # The flown loop's keywords, distinct per coordinate so that a swap shows.
        (
            SYNTH,
            ["--samples", "2", "--seed", "4", "--control-rate", "1000", "--torque-limit", "500", "--quantization", "6e-6",
             "--noise-q", "1e-6,2e-6,3e-6", "--noise-qd", "1e-5,2e-5,3e-5", "--initial-error", "0.5,0.4,0.3",
             "--initial-rate", "0.1", "--torque-rate-limit", "1e5"],
            {"samples": 2, "seed": 4, "control_rate": 1000, "torque_limit": 500, "quantization": 6e-6,
             "noise_q": [1e-6, 2e-6, 3e-6], "noise_qd": np.array([1e-5, 2e-5, 3e-5]), "initial_error": [0.5, 0.4, 0.3],
             "initial_rate": 0.1, "torque_rate_limit": 1e5},
        ),
    ],
)
def test_certify_equals_the_cli_json(cli, tmp_path, gains, flags, kwargs):
    want = cli.json("certify", "--model", MODEL, "--gains", gains, "--out", tmp_path / "cli.json", *flags)
    out = tmp_path / "py.json"
    got = fxt.certify(MODEL, gains, out=str(out), **kwargs)
    assert got == want
    if "epsilon" in kwargs:
        g = got["guarantee"]
        assert (g["samples"], g["random_draws"], g["epsilon"]) == (7, 4, 0.5)
    if "control_rate" in kwargs:
        loop = got["loop"]
        assert (loop["control"], loop["control_rate_hz"]) == ("sampled", 1000.0)
        assert loop["noise_qd"] == [1e-5, 2e-5, 3e-5] and loop["noise_q"] == [1e-6, 2e-6, 3e-6]
        assert loop["torque_rate_limit"] == [1e5] * 3
    assert json.loads(out.read_text()) == got


@needs_tomllib
def test_certify_with_a_gains_dict_certifies_its_text(cli, tmp_path):
    """A dict goes in as TOML text, read once: no file is written; the certificate names it
    `gains (dict)` and hashes that text."""
    with open(SYNTH, "rb") as f:
        gains = tomllib.load(f)
    want = fxt.certify(MODEL, SYNTH, samples=2)
    got = fxt.certify(MODEL, gains, samples=2)
    assert got["gains_file"] == "gains (dict)"
    assert len(got["gains_sha256"]) == 64 and got["gains_sha256"] != want["gains_sha256"]
    assert got["ok"] == want["ok"] and got["measured"] == want["measured"] and got["runs"] == want["runs"]


def test_certify_errors_have_the_cli_messages(cli, tmp_path):
    for args, kwargs in [
        (["--samples", "0"], {"samples": 0}),
        (["--dt", "-1"], {"dt": -1.0}),
        (["--confidence", "1.5"], {"confidence": 1.5}),
        (["--epsilon", "2"], {"epsilon": 2.0}),
    ]:
        msg = cli.error("certify", "--gains", SYNTH, "--out", tmp_path / "x.json", *args)
        with pytest.raises(ValueError) as e:
            fxt.certify(MODEL, SYNTH, **kwargs)
        assert str(e.value) == msg, args
    # A set-up outside the proof is refused; allowed, it is a simulation-only report.
    msg = cli.error("certify", "--gains", SYNTH, "--samples", "1", "--set", "controller.observer_surface=as-printed")
    with pytest.raises(ValueError) as e:
        fxt.certify(MODEL, SYNTH, samples=1, overrides={"controller.observer_surface": "as-printed"})
    assert str(e.value) == msg and "allow-simulation-only" in msg
    r = fxt.certify(MODEL, SYNTH, samples=1, allow_simulation_only=True, overrides={"controller.observer_surface": "as-printed"})
    assert (r["kind"], r["proof"], r["ok"], r["chain"]) == ("simulation_only", "none", False, None)
    for kwargs in [{"samples": 4, "epsilon": 0.5}, {"shard": "2/2"}, {"shard": (0, 0)}, {"horizon": "forever"}, {"settled_dt": float("nan")}]:
        with pytest.raises(ValueError):
            fxt.certify(MODEL, SYNTH, **kwargs)


# ----------------------------------------------------------------------------------------
# simulate
# ----------------------------------------------------------------------------------------

SHORT = {"duration": 2.0, "simulation.dt": 5e-4}
SHORT_FLAGS = ["--set", "duration=2.0", "--set", "simulation.dt=5e-4"]


def test_simulate_equals_the_cli_json_and_csv(cli, tmp_path):
    code, out, err = cli.run("simulate", CASE1, *SHORT_FLAGS, "--no-plots", "--out", tmp_path, "--json")
    assert code == 0, err
    want = json.loads(out)
    r = fxt.simulate(CASE1, **SHORT)
    got = r.summary
    assert without(got, "stats.wall_time", "files") == without(want, "stats.wall_time", "files")
    assert got["metrics"] == r.metrics and r.coordinates == want["coordinates"]
    # The CSV (full precision) holds the same series, column for column.
    path = tmp_path / "case1.csv"
    header = path.read_text().splitlines()[0].split(",")
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    n = len(r.coordinates)
    assert header[0] == "t" and np.array_equal(table[:, 0], r.t)
    assert len(header) == 1 + n * len(r.signals)
    for j, name in enumerate(r.signals):
        cols = table[:, 1 + j * n : 1 + (j + 1) * n]
        assert header[1 + j * n] == f"{name}_1"
        np.testing.assert_array_equal(cols, r[name], err_msg=name)
    assert r.e.shape == (len(r.t), 3) and r.T_hat is r["T_hat"]


@needs_tomllib
def test_simulate_override_forms_and_dict_scenarios_agree():
    base = fxt.simulate(CASE1, **SHORT)
    nested = fxt.simulate(CASE1, duration=2.0, simulation={"dt": 5e-4}, initial={})
    with open(CASE1, "rb") as f:
        sc = tomllib.load(f)
    from_dict = fxt.simulate(sc, **SHORT)
    sc["duration"], sc["simulation"]["dt"] = 2.0, 5e-4
    inline = fxt.simulate(sc)
    for r in (nested, from_dict, inline):
        assert r.metrics == base.metrics
        np.testing.assert_array_equal(r.e, base.e)
        np.testing.assert_array_equal(r.tau, base.tau)


def test_simulate_errors_have_the_cli_messages(cli):
    for flags, call, exc in [
        (["--set", "simulation.dt=-1"], lambda: fxt.simulate(CASE1, **{"simulation.dt": -1}), ValueError),
        (["--set", "simulation.dtt=1e-4"], lambda: fxt.simulate(CASE1, simulation={"dtt": 1e-4}), ValueError),
        (["--set", "initial.e=[0.1, 0.2]"], lambda: fxt.simulate(CASE1, initial={"e": [0.1, 0.2]}), ValueError),
        (["--set", "model=\"nope\""], lambda: fxt.simulate(CASE1, model="nope"), ValueError),
    ]:
        msg = cli.error("simulate", CASE1, *flags, "--no-plots", "--no-csv")
        with pytest.raises(exc) as e:
            call()
        assert str(e.value) == msg, flags
    msg = cli.error("simulate", "no/such/scenario.toml")
    with pytest.raises(FileNotFoundError) as e:
        fxt.simulate("no/such/scenario.toml")
    assert str(e.value) == msg
    with pytest.raises(ValueError, match="scenario: expected a path"):
        fxt.simulate(3.0)
    with pytest.raises(ValueError, match="simulation.dt = None"):
        fxt.simulate(CASE1, **{"simulation.dt": None})


def test_simulation_signals_are_named():
    r = fxt.simulate(CASE1, **SHORT)
    assert {"q", "qd", "e", "tau", "T", "T_hat", "s"} <= set(r.signals)
    with pytest.raises(AttributeError, match="signals: q, qd"):
        r.no_such_signal
    with pytest.raises(KeyError):
        r["no_such_signal"]
    assert "rad" in r.descriptions["e"]
    assert r.specialized


# ----------------------------------------------------------------------------------------
# synthesize
# ----------------------------------------------------------------------------------------


def test_synthesize_equals_the_cli_json(cli):
    want = cli.json("synthesize", "--budget", "3", "--accuracy", "1e-3", "--samples", "4", "--seed", "2")
    got = fxt.synthesize(MODEL, budget=3, accuracy=1e-3, samples=4, seed=2)
    assert without(got, "synthesis.seconds") == without(want, "synthesis.seconds")
    assert got["ok"] and got["certificate"]["samples"] == 4


def test_synthesize_errors_have_the_cli_messages(cli):
    for flags, kwargs in [
        (["--accuracy", "1e-3"], {"accuracy": 1e-3}),
        (["--budget", "3", "--min-gain", "10", "--max-gain", "1"], {"budget": 3, "min_gain": 10, "max_gain": 1}),
    ]:
        msg = cli.error("synthesize", *flags)
        with pytest.raises(ValueError) as e:
            fxt.synthesize(MODEL, **kwargs)
        assert str(e.value) == msg, flags
    with pytest.raises(ValueError, match="unknown gain `K9`"):
        fxt.synthesize(MODEL, budget=3, weights={"K9": 1.0})
