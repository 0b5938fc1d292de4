#!/usr/bin/env bash
# genie-inr set-up: the package with its test tools, and the system Chromium the browser test drives.
set -euo pipefail
cd "$(dirname "$0")"
if ! command -v chromium >/dev/null 2>&1 && [ ! -x /usr/bin/chromium ]; then
    # Debian's package; Playwright's own browser download is not used (it is not reachable here).
    if [ "$(id -u)" -eq 0 ]; then apt-get update && apt-get install -y chromium; else sudo apt-get update && sudo apt-get install -y chromium; fi
fi
# constraints.txt pins the CPU torch wheel; drop "-c constraints.txt" to keep the torch you have.
python -m pip install -e ".[dev]" -c constraints.txt
