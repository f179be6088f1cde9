#!/usr/bin/env bash
# Set up squidgets3d on a fresh machine (Debian 12/13, Python >= 3.11, root for apt):
#   1. Debian packages for headless rendering (EGL, OSMesa) and open3d (libusb);
#   2. a virtual environment in .venv with the project (editable) and its test extras;
#   3. Monado, the OpenXR runtime the live VR tests run against (scripts/install_monado.sh).
# Idempotent: a second run only checks. Fails with a message naming the step that failed.
set -euo pipefail

REPO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$REPO_ROOT"
PYTHON="${PYTHON:-python3}"
APT_PACKAGES=(libegl1 libgl1 libgl1-mesa-dri libegl-mesa0 libosmesa6 libusb-1.0-0 xvfb xdotool)  # xvfb: GLX headset and desktop window tests; xdotool: real X input for the desktop tests

step() { printf '==> %s\n' "$*"; }
fail() { printf 'setup failed: %s\n' "$*" >&2; exit 1; }

step "system packages: ${APT_PACKAGES[*]}"
missing=()
for pkg in "${APT_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ "${#missing[@]}" -gt 0 ]; then
    if [ "$(id -u)" -ne 0 ]; then
        fail "missing Debian packages ${missing[*]}; run as root or: sudo apt-get install ${missing[*]}"
    fi
    apt-get update -qq || fail "apt-get update"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" \
        >/dev/null || fail "apt-get install ${missing[*]}"
fi

step "python environment in .venv"
"$PYTHON" -c 'import sys; sys.exit(sys.version_info < (3, 11))' \
    || fail "$PYTHON is $("$PYTHON" --version 2>&1); squidgets3d needs Python >= 3.11"
[ -x .venv/bin/python ] || "$PYTHON" -m venv .venv || fail "python -m venv"
.venv/bin/python -m pip install -q --upgrade pip >/dev/null 2>&1 || true
.venv/bin/python -m pip install -q --disable-pip-version-check -e ".[test]" \
    || fail "pip install -e .[test]"

step "Monado (OpenXR runtime for the live tests)"
bash scripts/install_monado.sh || fail "scripts/install_monado.sh"

step "ready: .venv/bin/squidgets3d --help"
