"""Shared fixtures: the repository root (tests run there, as the CLI examples do) and the
`verify` CLI that the Python results are compared with.

The CLI is `$FXT_VERIFY` if set, else `verify` in the release directory of
`$CARGO_TARGET_DIR` or of `<repo>/target` (build it with
`cargo build --release --bin verify`). The comparisons need it: without it they fail
rather than skip, so that a green run always includes them.
"""
import json
import os
import pathlib
import subprocess

import pytest

import fxt

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _find_verify():
    if os.environ.get("FXT_VERIFY"):
        return pathlib.Path(os.environ["FXT_VERIFY"])
    dirs = [pathlib.Path(os.environ["CARGO_TARGET_DIR"])] if os.environ.get("CARGO_TARGET_DIR") else []
    dirs.append(ROOT / "target")
    for d in dirs:
        p = d / "release" / "verify"
        if p.exists():
            return p
    return None


@pytest.fixture(autouse=True)
def at_root(monkeypatch):
    """Every test runs in the repository root, so relative paths mean what the CLI's do."""
    monkeypatch.chdir(ROOT)


class Cli:
    """The `verify` binary."""

    def __init__(self, path):
        self.path = str(path)

    def run(self, *args):
        """`verify args…`: (exit code, stdout, stderr)."""
        p = subprocess.run([self.path, *map(str, args)], capture_output=True, text=True, cwd=ROOT)
        return p.returncode, p.stdout, p.stderr

    def json(self, *args):
        """The `--json` output of `verify args… --json` (whatever the exit code: a check
        that is not ok still prints its report)."""
        code, out, err = self.run(*args, "--json")
        assert out.strip(), f"verify {' '.join(map(str, args))} printed no JSON (exit {code}): {err}"
        return json.loads(out)

    def models(self):
        """The models compiled into the CLI (`verify models`)."""
        code, out, err = self.run("models")
        assert code == 0, err
        return [line.split()[0] for line in out.splitlines() if line.strip()]

    def error(self, *args):
        """The message `verify args…` prints after `error: ` (it must fail).

        Messages about an unknown model list the compiled models; where the module was
        built with other models than the CLI (`FXT_MODEL_DIR`), the list is the module's."""
        code, _, err = self.run(*args)
        assert code != 0, f"verify {' '.join(map(str, args))} did not fail"
        lines = err.splitlines()
        starts = [i for i, l in enumerate(lines) if l.startswith("error: ")]
        assert starts, err
        # The message runs to the end (TOML parse errors span several lines).
        msg = "\n".join(lines[starts[-1]:])[len("error: "):]
        ours, theirs = ", ".join(fxt.models()), ", ".join(self.models())
        return msg.replace(f"generated models: {theirs}", f"generated models: {ours}")


@pytest.fixture(scope="session")
def cli():
    path = _find_verify()
    if path is None or not path.exists():
        pytest.fail(
            "the verify CLI is needed for the comparisons: build it with "
            "`cargo build --release --bin verify` or set FXT_VERIFY to its path"
        )
    return Cli(path)
