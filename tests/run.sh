#!/usr/bin/env bash
# Runs every test of the project, as CI does: builds the whole workspace (the FMU
# shared library and the plant-server binaries are used by the tests as an importer
# or a controller would), installs into a venv the FMI importers the tests drive
# (FMPy, with SciPy for its cross-check validation, and libcosimpy, the Open
# Simulation Platform's libcosim) and the plant server's Python client (iceoryx2, the
# same 0.10.0 release as the Rust crate) with matplotlib for its example plot, then
# runs `cargo test` with the plant server's Zenoh transport built in; tests compile C and
# C++ importers and examples with gcc and g++.
# Needs only the Rust toolchain, gcc/g++ and Python 3.
set -euo pipefail
cd "$(dirname "$0")/.."

# The plant server's C++ example needs g++ (CI images may ship only gcc).
if ! command -v g++ >/dev/null 2>&1; then
    apt-get update -qq && apt-get install -y -qq g++ >/dev/null
fi

venv="$PWD/target/venv"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
# One requirements file per part of the project that drives a Python tool.
requirements=()
for file in tests/requirements/*.txt; do requirements+=(-r "$file"); done
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check "${requirements[@]}"
export ATTITUDE_PYTHON="$venv/bin/python"

# The plant server's Zenoh transport is a cargo feature; the tests build it, in the one
# build of the whole run (every command below names the same features).
features=(--features attitude-ipc/zenoh)

# Formatting and lints are gates like any test: rustfmt.toml's format, and clippy with
# every warning an error (each allowed lint is justified where it is allowed), with the
# feature and, for the plant server's library and binaries, without it.
status=0
cargo fmt --all --check || { echo "cargo fmt: the tree is not formatted (run cargo fmt --all)"; status=1; }
cargo clippy --release --workspace --all-targets "${features[@]}" -- -D warnings || { echo "cargo clippy: warnings"; status=1; }
cargo clippy --release -p attitude-ipc -- -D warnings || { echo "cargo clippy (attitude-ipc without zenoh): warnings"; status=1; }

cargo build --release --workspace --all-targets "${features[@]}"
log="$PWD/target/test-output.log"
# --no-fail-fast: a failure in one test binary still lets the others run and report.
cargo test --release --workspace --no-fail-fast "${features[@]}" 2>&1 | tee "$log" || status=$?
# One closing line for the whole run: cargo prints one summary per test binary, and
# the last of them (doc-tests) counts none.
awk '/^test result:/ { passed += $4; failed += $6 } END { printf "%d passed, %d failed\n", passed, failed }' "$log"
exit "$status"
