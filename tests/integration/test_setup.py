import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

STOCK_PATH = "/usr/sbin:/usr/bin:/sbin:/bin"


def _run(args, cwd, env, timeout):
    result = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert result.returncode == 0, (
        f"{' '.join(map(str, args))} exited {result.returncode}\n"
        f"--- stdout ---\n{result.stdout[-4000:]}\n--- stderr ---\n{result.stderr[-4000:]}"
    )
    return result


@pytest.mark.slow
def test_fresh_clone_sets_up_and_walks_with_stock_debian_path(tmp_path):
    """A fresh clone, with only Debian's PATH, runs scripts/setup.sh and then walks without falling."""
    if not Path("/usr/bin/python3").exists():
        pytest.skip("needs the system Python /usr/bin/python3 (stock Debian); this machine has none")
    if shutil.which("git") is None:
        pytest.skip("needs git to clone the repository")

    here = Path(__file__).resolve().parent
    root = subprocess.run(["git", "-C", str(here), "rev-parse", "--show-toplevel"],
                          capture_output=True, text=True, check=True).stdout.strip()
    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "--quiet", root, str(clone)], check=True, timeout=300)

    env = {k: v for k, v in os.environ.items()
           if k not in ("VIRTUAL_ENV", "PYTHONPATH", "PYTHONHOME", "PYTHON")}
    env["PATH"] = STOCK_PATH

    _run(["bash", "scripts/setup.sh"], clone, env, timeout=3600)
    python = clone / ".venv" / "bin" / "python"
    assert python.exists(), "setup.sh did not create .venv/bin/python"
    base = _run([str(python), "-c", "import sys; print(sys.base_prefix)"], clone, env, 60).stdout.strip()
    assert "pyenv" not in os.path.realpath(python) and "pyenv" not in base, \
        f".venv is built on a pyenv python ({os.path.realpath(python)}, base {base}), not the PATH's"

    _run([str(clone / ".venv" / "bin" / "simreg-drake"), "walk", "--out", "out", "--no-figures",
          "--duration", "2"], clone, env, timeout=600)
    summary = clone / "out" / "summary.json"
    assert summary.exists(), "the walk wrote no out/summary.json"
    assert json.loads(summary.read_text())["fell"] is False
