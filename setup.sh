#!/usr/bin/env bash
# genie-inr set-up, idempotent: a virtual environment .venv with the package, its test tools and the pinned CPU
# torch, and the system Chromium the editor's browser test drives. `make demo` and `make test` run it first.
# A second run finds the stamp .venv/.setup-stamp (keyed on pyproject.toml, constraints.txt, this file and
# src/genie_inr/version.py) and returns at once. Users who manage their own environment skip this script:
# pip install -e ".[dev]".
set -euo pipefail
cd "$(dirname "$0")"

VENV=.venv
STAMP="$VENV/.setup-stamp"
KEY="$(cat pyproject.toml constraints.txt setup.sh src/genie_inr/version.py | sha256sum | cut -d' ' -f1)"

if [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$KEY" ] && [ -x "$VENV/bin/python" ]; then
    echo "setup.sh: $VENV is set up (pyproject.toml, constraints.txt, setup.sh and the version unchanged); nothing to do"
    exit 0
fi

# 1. Chromium, for tests/view/test_browser.py only (Playwright drives the system browser; its own browser
#    download is not used). --no-install-recommends keeps it to the browser and its libraries.
if command -v chromium >/dev/null 2>&1 || [ -x /usr/bin/chromium ]; then
    echo "setup.sh: chromium is installed ($(command -v chromium || echo /usr/bin/chromium))"
else
    if [ "$(id -u)" -eq 0 ]; then
        AS_ROOT=""
    elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
        AS_ROOT="sudo -n"
    else
        AS_ROOT=none
    fi
    if [ "$AS_ROOT" != none ]; then
        echo "setup.sh: installing Debian's chromium (the browser test drives it), without recommended packages"
        $AS_ROOT apt-get update -qq
        $AS_ROOT env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends chromium
    else
        echo "setup.sh: skipping Chromium: it is not installed, and installing it needs root or sudo without a"
        echo "          password. Everything else works; the browser test (tests/view/test_browser.py) will skip."
    fi
fi

# 2. The virtual environment with the package (editable) and the dev tools; constraints.txt pins the CPU torch.
if [ ! -x "$VENV/bin/python" ]; then
    echo "setup.sh: creating the virtual environment $VENV"
    python3 -m venv "$VENV"
fi
echo "setup.sh: installing genie-inr with its dev tools into $VENV: pip install -e \".[dev]\" -c constraints.txt"
"$VENV/bin/python" -m pip install -q -e ".[dev]" -c constraints.txt
echo "$KEY" >"$STAMP"
echo "setup.sh: done; $VENV/bin/genie-inr is the CLI (or: source $VENV/bin/activate)"
