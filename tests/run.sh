#!/usr/bin/env bash
# Runs every test of the project, as CI does: builds the whole workspace (the FMU
# shared library and the plant-server binaries are used by the tests as an importer
# or a controller would), installs into a venv the FMI importers the tests drive
# (FMPy, with SciPy for its cross-check validation, and libcosimpy, the Open
# Simulation Platform's libcosim) and the Python package (`pip install ./python`,
# built by maturin into the workspace's target directory) with pytest, pandas,
# polars, Gymnasium, matplotlib, the Rerun SDK (the 3D views' tests read .rrd
# files back with it) and eclipse-zenoh with cryptography (the Zenoh client's tests
# and their certificates), then runs `cargo test` (with the plant server's Zenoh
# transport built in) and `pytest python/tests`; tests compile C and C++ importers
# and examples with gcc and g++. Needs only the Rust toolchain, gcc/g++ and Python 3.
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

# The Python package, as `pip install ./python` installs it, without an isolated
# build environment (maturin is a requirement above, and must be on PATH). maturin
# builds into the workspace's target directory; the cargo commands below take its
# pyo3 settings, so they reuse that build instead of building pyo3 and the extension
# again.
PATH="$venv/bin:$PATH" "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-build-isolation ./python
export PYO3_BUILD_EXTENSION_MODULE=1
for config in target/maturin/pyo3-config-*.txt; do
    if [ -e "$config" ]; then export PYO3_CONFIG_FILE="$PWD/$config"; fi
done

# The plant server's Zenoh transport is a cargo feature; the tests build it, in the one
# build of the workspace (every cargo command below names the same features). maturin
# built the Python package above without it (the package uses only the local client),
# so cargo compiles attitude-ipc and the extension once more, with it: those two
# crates, not the workspace.
features=(--features attitude-ipc/zenoh)

# Formatting and lints are gates like any test: rustfmt.toml's format, and clippy with
# every warning an error (each allowed lint is justified where it is allowed), with the
# feature and, for the plant server's library and binaries, without it.
# A gate that fails is named again in the closing line, so it is not lost in the log.
status=0
failed_gates=()
gate_failed() { echo "$1"; failed_gates+=("$1"); status=1; }
cargo fmt --all --check || gate_failed "cargo fmt: the tree is not formatted (run cargo fmt --all)"
cargo clippy --release --workspace --all-targets "${features[@]}" -- -D warnings || gate_failed "cargo clippy: warnings"
cargo clippy --release -p attitude-ipc -- -D warnings || gate_failed "cargo clippy (attitude-ipc without zenoh): warnings"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --quiet "${features[@]}" || gate_failed "cargo doc: warnings"

cargo build --release --workspace --all-targets "${features[@]}"
log="$PWD/target/test-output.log"
# --no-fail-fast: a failure in one test binary still lets the others run and report.
cargo test --release --workspace --no-fail-fast "${features[@]}" 2>&1 | tee "$log" || status=$?
# The Python package's tests, against the binaries just built (from the workspace
# root, so `import attitude` is the installed package, not python/attitude).
"$venv/bin/python" -m pytest python/tests -p no:cacheprovider 2>&1 | tee -a "$log" || status=$?
# One closing line for the whole run: cargo prints one summary per test binary (the
# last of them, doc-tests, counts none) and pytest one line of counts at its end.
awk '/^test result:/ { passed += $4; failed += $6 }
     /^=+ .*(passed|failed|error).* in [0-9.]+s/ {
         for (i = 2; i < NF; i++) {
             if ($(i + 1) ~ /^passed/) passed += $i
             if ($(i + 1) ~ /^(failed|errors?)/) failed += $i
         }
     }
     END { printf "%d passed, %d failed\n", passed, failed }' "$log"
for gate in "${failed_gates[@]}"; do echo "gate failed: $gate"; done
exit "$status"
