"""Running ``simreg-drake``: as a subprocess (the real entry point) or in process (:func:`simreg_drake.cli.main`)."""

import os
import subprocess
import sys
from pathlib import Path

import simreg_drake

ROOT = Path(simreg_drake.__file__).resolve().parents[1]
"""The checkout under test (the repository root)."""

ERROR_PREFIX = "simreg-drake: error: "
"""The documented start of a bad-input message (``simreg-drake: error: <field>: <accepted range>``)."""


def subprocess_env(**extra) -> dict:
    """The environment of a child ``python -m simreg_drake``: the package under test first on its path."""
    env = {**os.environ, **extra}
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))
    return env


def run_cli(args, cwd, timeout=300, **popen):
    """``python -m simreg_drake ARGS`` in ``cwd``: the CompletedProcess (text, stdout and stderr captured)."""
    return subprocess.run([sys.executable, "-m", "simreg_drake", *map(str, args)], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, env=subprocess_env(), **popen)


def main_exit_code(argv) -> int:
    """The exit code of :func:`simreg_drake.cli.main` on ``argv`` (argparse's SystemExit included)."""
    from simreg_drake.cli import main
    try:
        return main([str(a) for a in argv])
    except SystemExit as e:
        return e.code


def error_lines(stderr: str) -> list[str]:
    """The lines of stderr that carry an error (``... error: ...``)."""
    return [line for line in stderr.splitlines() if "error: " in line]
