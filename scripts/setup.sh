#!/usr/bin/env bash
# Installs what the walk and the tests need on a fresh Debian machine (run as root).
set -euo pipefail
cd "$(dirname "$0")/.."
if command -v apt-get >/dev/null 2>&1 && { ! command -v dot >/dev/null || ! command -v chromium >/dev/null; }; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq graphviz chromium >/dev/null
fi
python -m pip install -q -e ".[test]"
