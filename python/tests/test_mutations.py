"""Mutation corpora of the Python API: seeded mutants of the numeric arrays given to the
dynamics methods and of the dicts given as gains and model parameters.

Every mutant must end in a Python exception of the kinds the package documents
(``ValueError``, ``TypeError``; ``RuntimeError`` for a simulation that stopped) or in a
result whose every number is finite: never a crash, a panic turned into
``RuntimeError("internal error ...")``, an array holding ``inf``/``NaN``, or a report
with a ``None`` where the unmutated input has a number. The count of each outcome is
printed (``pytest -s`` shows it; it is printed through ``capsys.disabled()`` either way).

The mutants that once failed are listed in ``tests/mutations/regressions.txt`` (kind,
seed, what the mutation did) and replayed first.
"""
import copy
import collections
import math
import pathlib
import random

import numpy as np
import pytest

# NumPy's own warning when it reads a complex mutant as float64 (the real part) is not
# what the corpus checks.
pytestmark = pytest.mark.filterwarnings("ignore::numpy.exceptions.ComplexWarning")

import fxt

try:
    import tomllib
except ImportError:  # Python < 3.11
    tomllib = None

MODEL = "paper_robot"
ARRAY_MUTANTS = 1000
DICT_MUTANTS = 1000
HERE = pathlib.Path(__file__).resolve().parent

EXTREMES = [
    math.nan, math.inf, -math.inf, 1e308, -1e308, 1.7976931348623157e308, 5e-324,
    2.2250738585072014e-308, 1e-300, 1e200, -1e200, 1e16, -0.0, 0.0,
    "abc", "", "1e", "é", "💥", None, [1.0, 2.0], {}, True, 10**400, complex(1, 1),
    np.float32(np.inf), np.float64(np.nan), np.int64(7), "nan", "inf",
]

Q = [0.1, -0.2, 0.3]
QD = [0.5, 0.0, -1.0]
QDD = [1.0, -2.0, 0.5]
TAU = [10.0, -3.0, 1.0]

# name -> arguments of the method
METHODS = {
    "mass_matrix": ["q"],
    "coriolis_matrix": ["q", "qd"],
    "mass_and_coriolis": ["q", "qd"],
    "gravity_torque": ["q"],
    "inverse_dynamics": ["q", "qd", "qdd"],
    "forward_dynamics": ["q", "qd", "tau"],
    "base_twist": ["q", "qd"],
}
BASE = {"q": Q, "qd": QD, "qdd": QDD, "tau": TAU}

# What a mutant may raise: the package's documented exceptions (a RuntimeError only when
# it is not the "internal error" of a caught panic).
ALLOWED = (ValueError, TypeError, OverflowError)


def regressions(kind):
    out = []
    for line in (HERE / "mutations" / "regressions.txt").read_text().splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        k, seed, description = line.split(" ", 2)
        if k == kind:
            out.append((int(seed), description))
    return out


def non_finite(x, path="result"):
    """The path of the first non-finite number in `x` (arrays, dicts, lists), or None."""
    if isinstance(x, np.ndarray):
        if x.dtype.kind in "fc" and not np.all(np.isfinite(x)):
            idx = tuple(int(i) for i in np.argwhere(~np.isfinite(x))[0])
            return f"{path}{list(idx)} = {x[idx]}"
        return None
    if isinstance(x, float):
        return None if math.isfinite(x) else f"{path} = {x}"
    if isinstance(x, dict):
        for k, v in x.items():
            p = non_finite(v, f"{path}[{k!r}]")
            if p:
                return p
    if isinstance(x, (list, tuple)):
        for i, v in enumerate(x):
            p = non_finite(v, f"{path}[{i}]")
            if p:
                return p
    return None


def nones(x, path=""):
    """The paths of the `None`s in a report (list indices as `[]`)."""
    if x is None:
        return {path}
    if isinstance(x, dict):
        return set().union(*[nones(v, f"{path}.{k}") for k, v in x.items()]) if x else set()
    if isinstance(x, list):
        return set().union(*[nones(v, f"{path}[]") for v in x]) if x else set()
    return set()


class Tally:
    def __init__(self, what):
        self.what = what
        self.counts = collections.Counter()
        self.failures = []

    def add(self, seed, description, outcome, failed):
        self.counts[outcome] += 1
        if failed:
            self.failures.append(f"{seed} {description}  => {outcome}")

    def report(self, capsys):
        with capsys.disabled():
            print(f"\n{self.what}: {sum(self.counts.values())} mutants")
            for label, n in sorted(self.counts.items()):
                print(f"  {n:>5}  {label}")

    def finish(self, capsys, kind):
        self.report(capsys)
        assert not self.failures, (
            f"failed mutants (add them to tests/mutations/regressions.txt as `{kind} seed description` once fixed):\n"
            + "\n".join(self.failures)
        )


def call(f):
    """`(outcome label, failed)` of calling `f`."""
    try:
        result = f()
    except RuntimeError as e:
        if "internal error" in str(e):
            return f"PANIC: {e}", True
        return "RuntimeError (reported stop)", False
    except ALLOWED as e:
        return f"{type(e).__name__}", False
    bad = non_finite(result)
    if bad:
        return f"NON-FINITE {bad}", True
    return "finite result", False


# ----------------------------------------------------------------------------------------
# Arrays
# ----------------------------------------------------------------------------------------


def mutate_array(rng, v):
    """A mutant of state array `v` (or of what an earlier step left) and what was done."""
    v = list(v) if isinstance(v, list) else [v]
    op = rng.randrange(8) if v else 5
    if op <= 3:
        i = rng.randrange(len(v))
        x = rng.choice(EXTREMES)
        v[i] = x
        return v, f"item {i} -> {x!r}"
    if op == 4:
        return v[:-1], "last item dropped"
    if op == 5:
        return v + [v[0] if v else 0.1], "item appended"
    if op == 6:
        k = rng.choice([0, 1, 2, 5])
        return [v] * k, f"batch of {k}"
    x = rng.choice(EXTREMES)
    return x, f"whole array -> {x!r}"


def array_mutant(seed):
    rng = random.Random(seed)
    name = rng.choice(sorted(METHODS))
    args = {a: list(BASE[a]) for a in METHODS[name]}
    steps = []
    for _ in range(1 + rng.randrange(2)):
        a = rng.choice(METHODS[name])
        args[a], what = mutate_array(rng, args[a])
        steps.append(f"{a} {what}")
    if rng.randrange(3) == 0:
        # As NumPy arrays where possible (object arrays for mixed values).
        for a, v in args.items():
            try:
                args[a] = np.array(v)
            except (ValueError, TypeError, OverflowError):
                pass
        steps.append("as numpy")
    return name, args, f"{name}: " + "; ".join(steps)


def run_array(model, fixed, seed):
    name, args, description = array_mutant(seed)
    m = model if name != "base_twist" or rng_free(seed) else fixed
    outcome, failed = call(lambda: getattr(m, name)(*[args[a] for a in METHODS[name]]))
    return description, outcome, failed


def rng_free(seed):
    """Half of the base_twist mutants go to a fixed-base model (which must refuse)."""
    return seed % 4 != 3


@pytest.fixture(scope="module")
def models():
    fixed = [n for n in fxt.models() if not fxt.Model(n).free_floating]
    return fxt.Model(MODEL), fxt.Model(fixed[0]) if fixed else fxt.Model(MODEL)


def test_committed_array_regressions_replay(models, capsys):
    tally = Tally("array regressions")
    for seed, description in regressions("array"):
        got, outcome, failed = run_array(*models, seed)
        assert got == description, f"seed {seed}: the mutator changed; update regressions.txt"
        tally.add(seed, got, outcome, failed)
    tally.finish(capsys, "array")


def test_array_mutants_raise_or_return_finite_values(models, capsys):
    tally = Tally("Python arrays")
    for seed in range(ARRAY_MUTANTS):
        description, outcome, failed = run_array(*models, seed)
        tally.add(seed, description, outcome, failed)
    assert tally.counts["finite result"] * 10 >= ARRAY_MUTANTS, "the corpus no longer reaches the dynamics"
    tally.finish(capsys, "array")


# ----------------------------------------------------------------------------------------
# Dicts: gains (check, and a short simulate) and model parameters
# ----------------------------------------------------------------------------------------

SYNTH = "verify/gains/synthesized_3s.toml"
PREMISE = {"t_max": [1.0, 4.7, 24.0], "t_rate_max": 0.7, "t_jump": 0.01}
SHORT = {"duration": 0.01, "simulation": {"dt": 1e-3}}


def leaves(d, path=()):
    """Paths of the numbers (and number arrays' items) of a nested dict."""
    for k, v in d.items():
        if isinstance(v, dict):
            yield from leaves(v, path + (k,))
        elif isinstance(v, list):
            for i in range(len(v)):
                yield path + (k, i)
        else:
            yield path + (k,)


def get_parent(d, path):
    for k in path[:-1]:
        d = d[k]
    return d


def mutate_dict(rng, d):
    """A mutant of nested dict `d` and what was done."""
    d = copy.deepcopy(d)
    paths = list(leaves(d))
    steps = []
    for _ in range(1 + rng.randrange(2)):
        path = rng.choice(paths)
        parent = get_parent(d, path)
        key = path[-1]
        if key not in parent if isinstance(parent, dict) else key >= len(parent):
            continue
        op = rng.randrange(6)
        if op <= 3:
            x = rng.choice(EXTREMES)
            parent[key] = x
            steps.append(f"{'.'.join(map(str, path))} -> {x!r}")
        elif op == 4 and isinstance(parent, dict):
            del parent[key]
            steps.append(f"{'.'.join(map(str, path))} deleted")
        elif isinstance(parent, dict):
            parent[f"{key}_x"] = 1.0
            steps.append(f"unknown key next to {'.'.join(map(str, path))}")
        else:
            parent.append(parent[0])
            steps.append(f"{'.'.join(map(str, path[:-1]))} one item longer")
    return d, "; ".join(steps) or "unchanged"


def report_outcome(report, base_nones):
    """A check report: no non-finite number and no `None` where the base has none."""
    bad = non_finite(report)
    if bad:
        return f"NON-FINITE {bad}", True
    # Optional values that a mutant may leave absent (an equilibrium that does not exist,
    # a requirement not stated); any other None stands for a non-finite number.
    optional = (".e_star", ".budget", ".budget_met", ".torque_limit", ".accuracy", ".estimate")
    extra = {p for p in nones(report) - base_nones if not p.endswith(optional)}
    if extra:
        return f"NON-FINITE None at {sorted(extra)[:3]}", True
    return ("check report (ok)" if report.get("ok") else "check report (not ok)"), False


@pytest.fixture(scope="module")
def gains():
    if tomllib is None:
        pytest.skip("tomllib (Python >= 3.11) reads the gain file into a dict")
    with open(pathlib.Path(__file__).resolve().parents[2] / SYNTH, "rb") as f:
        g = tomllib.load(f)
    base = fxt.check(MODEL, g, **PREMISE)
    return g, nones(base)


def dict_mutant(gains, seed):
    """`(description, outcome, failed)` of dict mutant `seed`: 3 in 4 gain dicts through
    `check`, 1 in 8 gain dicts through a 0.01 s `simulate`, 1 in 8 parameter dicts."""
    rng = random.Random(seed)
    g, base_nones = gains
    kind = seed % 8
    if kind == 7:
        params = fxt.Model(MODEL).params
        p, what = mutate_dict(rng, params)
        outcome, failed = call(lambda: fxt.Model(MODEL, params=p).mass_and_coriolis(Q, QD))
        return f"params: {what}", outcome, failed
    m, what = mutate_dict(rng, g)
    if kind == 6:
        # Only the three gain sections go inline into a scenario.
        inline = {k: v for k, v in m.items() if k in ("observer", "surface", "reaching")}
        outcome, failed = call(lambda: fxt.simulate(gains=inline, **SHORT).metrics)
        return f"simulate gains: {what}", outcome, failed
    try:
        report = fxt.check(MODEL, m, **PREMISE)
    except RuntimeError as e:
        if "internal error" in str(e):
            return f"check gains: {what}", f"PANIC: {e}", True
        return f"check gains: {what}", "RuntimeError", False
    except ALLOWED as e:
        return f"check gains: {what}", type(e).__name__, False
    outcome, failed = report_outcome(report, base_nones)
    return f"check gains: {what}", outcome, failed


def test_committed_dict_regressions_replay(gains, capsys):
    tally = Tally("dict regressions")
    for seed, description in regressions("dict"):
        got, outcome, failed = dict_mutant(gains, seed)
        assert got == description, f"seed {seed}: the mutator changed; update regressions.txt"
        tally.add(seed, got, outcome, failed)
    tally.finish(capsys, "dict")


def test_dict_mutants_raise_or_return_finite_reports(gains, capsys):
    tally = Tally("Python dicts (gains, params)")
    for seed in range(DICT_MUTANTS):
        description, outcome, failed = dict_mutant(gains, seed)
        tally.add(seed, description, outcome, failed)
    reached = sum(n for k, n in tally.counts.items() if k.startswith(("check report", "finite")))
    assert reached * 10 >= DICT_MUTANTS, "the corpus no longer reaches the check"
    tally.finish(capsys, "dict")
