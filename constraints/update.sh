#!/usr/bin/env bash
# Regenerate constraints/ci.txt: the == pins of every package that the test environment and the
# extras install (transitive ones included), from a fresh virtual environment that installs the
# newest releases pip finds of `.[all,test]` plus pyNastran (--no-deps, see pyproject.toml).
#
#   bash constraints/update.sh            # with python3 (CI's Python: 3.11)
#   PYTHON=python3.11 bash constraints/update.sh
#
# Then run the README's test command (it installs with these pins), and commit the file if it
# passes.  The pins are those of the Python that ran this script; packages needed only on other
# Pythons (tomli on 3.10) are left unpinned there.
set -euo pipefail
cd "$(dirname "$0")/.."
py=${PYTHON:-python3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$py" -m venv "$tmp/venv"
# shellcheck disable=SC1091
. "$tmp/venv/bin/activate"
pip install --quiet --upgrade ".[all,test]"
pip install --quiet --no-deps "pyNastran>=1.4"
{
    echo "# Pins of the test environment and of every extra, from constraints/update.sh"
    echo "# ($(python -c 'import platform, sys; print(f"Python {platform.python_version()}, {sys.platform}")'), $(date -u +%Y-%m-%d))."
    echo "# Used by the README's test command and by .ci/run (pip install -c constraints/ci.txt ...)."
    pip freeze --exclude antires_sym --exclude antires-sym | LC_ALL=C sort -f
} > constraints/ci.txt.new
mv constraints/ci.txt.new constraints/ci.txt
echo "constraints/ci.txt: $(grep -c '==' constraints/ci.txt) pins"
