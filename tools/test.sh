#!/usr/bin/env bash
# Install cara with everything its tests need, then run the default test suite.
# Used verbatim by the README and by .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v chromium >/dev/null 2>&1 || ! command -v pdftoppm >/dev/null 2>&1; then
  # Browser tests load report.html in real headless Chromium (Debian package); the PDF test
  # renders report.pdf's pages with pdftoppm (poppler-utils).
  if [ "$(id -u)" = 0 ]; then
    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium poppler-utils) >/dev/null
  else
    echo "tools/test.sh: Debian 'chromium' and 'poppler-utils' are needed for the browser tests: sudo apt-get install chromium poppler-utils" >&2
    exit 1
  fi
fi
python -m pip install -q -e '.[test]'
python -m ruff check cara tests benchmarks
# The slow tests run here too (pyproject's default leaves them out of a plain `pytest`).
exec python -m pytest -q -m "slow or not slow" "$@"
