#!/usr/bin/env bash
# Sets up a fresh clone (stock Debian 12/13, or any machine with python3 >= 3.11):
#   - with apt-get (as root, or through sudo), installs what is missing of
#     python3, python3-venv, graphviz (dot) and chromium; nothing when all are there;
#   - creates .venv in the repository root (re-creates it when broken) and
#     installs the package with its test extra there: pip install -e ".[test]".
# Then: .venv/bin/simreg-drake walk --out out   or   .venv/bin/python -m pytest -q
# Idempotent: a second run checks and exits in about a second.  PYTHON=/path/to/python3
# picks the interpreter for .venv (default: python3 on the PATH).  Removing
# .venv/.setup-stamp forces the pip install to run again.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
unset PYTHONPATH PYTHONHOME

say() { echo "setup: $*"; }
die() { echo "setup: error: $*" >&2; exit 1; }

venv=.venv
stamp=$venv/.setup-stamp

venv_ok() {  # the .venv's python runs, is >= 3.11 and has pip
  [ -x "$venv/bin/python" ] &&
    "$venv/bin/python" -c 'import sys, pip; sys.exit(sys.version_info < (3, 11))' >/dev/null 2>&1
}
can_venv() {  # "$1" -m venv can make a venv with pip (Debian: needs python3-venv)
  "$1" -c 'import venv, ensurepip; ensurepip.version()' >/dev/null 2>&1
}
find_python() { py=${PYTHON:-$(command -v python3 || true)}; }

# --- system packages -------------------------------------------------------
need=()
command -v dot >/dev/null 2>&1 || need+=(graphviz)
command -v chromium >/dev/null 2>&1 || need+=(chromium)
find_python
if ! venv_ok; then
  if [ -z "$py" ] || ! "$py" -c '' >/dev/null 2>&1; then
    [ -n "${PYTHON:-}" ] && die "PYTHON=$PYTHON does not run"
    need+=(python3 python3-venv)
  elif ! "$py" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
    die "$py is Python $("$py" -c 'import platform; print(platform.python_version())'); simreg_drake needs >= 3.11 (run with PYTHON=/path/to/python3.11-or-newer)"
  elif ! can_venv "$py"; then
    need+=(python3-venv)
  fi
fi

if [ ${#need[@]} -eq 0 ]; then
  say "system packages present (dot, chromium, python3 venv)"
else
  if [ "$(id -u)" -eq 0 ]; then
    sudo=()
  elif command -v sudo >/dev/null 2>&1; then
    sudo=(sudo)
  else
    sudo=(none)
  fi
  if ! command -v apt-get >/dev/null 2>&1 || [ "${sudo[*]}" = none ]; then
    die "missing: ${need[*]}; install them (Debian: apt-get install ${need[*]}, as root) and run again"
  fi
  log=$(mktemp)
  trap 'rm -f "$log"' EXIT
  apt_get() {
    "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive \
      apt-get -q -y -o DPkg::Lock::Timeout=600 "$@" >"$log" 2>&1 ||
      { tail -n 20 "$log" >&2; die "apt-get $* failed (output above)"; }
  }
  say "installing with apt-get${sudo:+ (${sudo[*]})}: ${need[*]}"
  apt_get update
  apt_get install "${need[@]}"
  for c in dot chromium; do
    command -v "$c" >/dev/null 2>&1 || die "$c is still missing after apt-get install"
  done
  hash -r
  find_python
fi

# --- the virtual environment -----------------------------------------------
if ! venv_ok; then
  [ -n "$py" ] || die "no python3 on the PATH"
  "$py" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null ||
    die "$py is older than Python 3.11 (requires-python >= 3.11)"
  can_venv "$py" ||
    die "$py -m venv cannot install pip (Debian: apt-get install python3-venv)"
  exe=$("$py" -c 'import sys; print(sys.executable)')
  ver=$("$py" -c 'import platform; print(platform.python_version())')
  if [ -e "$venv" ] || [ -L "$venv" ]; then
    say "$venv is broken (its python does not run or has no pip): re-creating it"
    rm -rf "$venv"
  fi
  say "creating $venv with $exe ($ver)"
  "$exe" -m venv "$venv" || die "$exe -m venv $venv failed"
  venv_ok || die "$venv was created but its python or pip does not work"
fi

# --- the package -----------------------------------------------------------
want=$(cat pyproject.toml scripts/setup.sh | sha256sum | cut -d' ' -f1)
name=$("$venv/bin/python" -c 'import tomllib; print(tomllib.load(open("pyproject.toml", "rb"))["project"]["name"])')
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ] &&
   "$venv/bin/python" -c "import importlib.metadata as m; m.distribution('$name')" >/dev/null 2>&1; then
  say "$name[test] already installed in $venv (pyproject.toml unchanged)"
else
  rm -f "$stamp"
  # pip >= 21.3 installs a pyproject-only package in editable mode (Debian 12 ships 23.0)
  if ! "$venv/bin/python" -c 'import sys, pip; sys.exit(tuple(map(int, pip.__version__.split(".")[:2])) < (21, 3))'; then
    say "upgrading $venv's pip (editable installs need >= 21.3)"
    "$venv/bin/python" -m pip install -q --upgrade 'pip>=21.3'
  fi
  say "installing $name[test] into $venv (pip install -e)"
  "$venv/bin/python" -m pip install -q -e ".[test]" || die "pip install -e .[test] failed"
  echo "$want" >"$stamp"
fi
say "done: .venv/bin/simreg-drake walk --out out; .venv/bin/python -m pytest -q"
