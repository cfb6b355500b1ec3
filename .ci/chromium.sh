#!/usr/bin/env bash
# Install Debian's chromium when it is missing: tests/test_replay.py renders an exported
# replay in it (headless, software WebGL) and fails, on purpose, without it.
set -euo pipefail
if [ ! -x /usr/bin/chromium ]; then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y chromium
fi
/usr/bin/chromium --version
