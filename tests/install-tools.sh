#!/bin/sh
# The programs the test suite uses as independent readers, installed where the machine allows.
#
# The tests read our outputs back with outside tools: Debian's chromium opens the report pages.
# Each is looked for on the PATH first; what is missing is installed with apt-get when this runs
# as root on Debian (or with sudo, when it needs no password). Anywhere else the script names what
# is missing and how to get it, and fails: the tests that need a tool never skip quietly.
# Run from anywhere: `sh tests/install-tools.sh` (the README's test command runs it first).
set -eu

# command on the PATH -> the Debian package that provides it
TOOLS="chromium:chromium"

missing=""
for pair in $TOOLS; do
    cmd=${pair%%:*}
    pkg=${pair#*:}
    if ! command -v "$cmd" >/dev/null 2>&1; then
        missing="$missing $pkg"
    fi
done
if [ -z "$missing" ]; then
    exit 0
fi

if ! command -v apt-get >/dev/null 2>&1; then
    echo "tests/install-tools.sh: the tests need:$missing (Debian package names); this machine has" \
        "no apt-get: install them with its package manager (or set CHROMIUM=/path/to/chromium)" >&2
    exit 1
fi
if [ "$(id -u)" -eq 0 ]; then
    SUDO=""
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    SUDO="sudo -n"
else
    echo "tests/install-tools.sh: the tests need:$missing; installing them takes root:" \
        "sudo apt-get install$missing (then run the tests again)" >&2
    exit 1
fi
echo "tests/install-tools.sh: installing$missing with apt-get" >&2
$SUDO apt-get update -q >&2
# shellcheck disable=SC2086  # the package list is meant to split
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q $missing >&2
