# The two commands a newcomer runs (see README.md):
#   make demo   installs what is missing, builds, and runs the main job on the built-in example
#   make test   installs what is missing, lints (rustfmt, clippy, rustdoc) and runs every test
#               (Rust with and without GTSAM, C++, and the Python package's pytest suite)
#   make python installs what is missing and the Python package (`import clamp`) into the
#               active Python environment (`pip install ./python`)
CARGO ?= cargo
CMAKE ?= cmake
JOBS ?= 2
BUILD_DIR ?= build
DEMO_DIR ?= clamp-demo
PREFIX ?= /usr/local
PYTHON ?= python3
# The virtual environment `make test-python` installs the Python package into.
VENV ?= $(BUILD_DIR)/venv

.PHONY: all deps build demo python test lint test-rust test-rust-nogtsam test-cpp test-python python-env cpp install-cpp clean

all: build

deps:
	bash scripts/install-deps.sh

build: deps
	$(CARGO) build --release --locked

# The built-in example end to end (`clamp demo --help`): learn CLAMP's box-closing skill,
# reproduce it on the JACO2 without and with CLAMP's obstacle and with the paper's failure case,
# check every reproduction, and write trajectories, reports, figures and a summary.
demo: build
	./target/release/clamp demo --out $(DEMO_DIR)

# The Python package, built in release (with GTSAM when the system has it; python/build_backend.py),
# into whatever environment $(PYTHON) belongs to: a virtual environment, conda, or the user's.
python: deps
	$(PYTHON) -m pip install ./python

# test-python right after test-rust: the GTSAM build of the `clamp` binary it compares with is then
# the one on disk.
test: deps lint test-rust test-python test-rust-nogtsam test-cpp

# The habits CI holds the code to: formatted, no clippy warning in either feature set, every
# public item documented and every doc link resolving. One clippy run per feature set covers the
# library and the Python crate: run separately, the library would be checked twice.
# CLAMP_LINT_ONLY=1: clippy and rustdoc link nothing, so build.rs skips the C++ library, which
# the tests' build then compiles once.
lint:
	$(CARGO) fmt --all --check
	CLAMP_LINT_ONLY=1 $(CARGO) clippy --locked --workspace --all-targets -- -D warnings
	$(CARGO) clippy --locked --workspace --all-targets --no-default-features -- -D warnings
	CLAMP_LINT_ONLY=1 RUSTDOCFLAGS="-D warnings" $(CARGO) doc --locked --no-deps

test-rust:
	$(CARGO) test --locked

test-rust-nogtsam:
	$(CARGO) test --locked --no-default-features

# A virtual environment with the Python package's build and test requirements (matplotlib: the
# examples' optional figures, which the tests draw).
python-env:
	test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -q --disable-pip-version-check 'maturin>=1.9,<2' 'numpy>=1.21' 'pytest>=7' 'matplotlib>=3.5'

# The Python package installed into $(VENV) by the README's command (`pip install ./python`),
# in the dev profile (the library is compiled once for it and the `clamp` binary), then its pytest
# suite, which compares its numbers with the `clamp` binary's (target/debug/clamp). Not the
# `test` profile `cargo test` builds in: maturin would then build the module as a test harness.
test-python: python-env
	$(CARGO) build --locked --bin clamp
	PATH="$(abspath $(VENV))/bin:$$PATH" MATURIN_PEP517_ARGS="--profile dev --locked" $(VENV)/bin/pip install -q --disable-pip-version-check --no-build-isolation --force-reinstall --no-deps ./python
	$(VENV)/bin/python -m pytest -q -p no:cacheprovider python/tests

cpp:
	$(CMAKE) -S cpp -B $(BUILD_DIR)/cpp -DCMAKE_BUILD_TYPE=Release
	$(CMAKE) --build $(BUILD_DIR)/cpp -j $(JOBS)

test-cpp: cpp
	ctest --test-dir $(BUILD_DIR)/cpp --output-on-failure

install-cpp: cpp
	$(CMAKE) --install $(BUILD_DIR)/cpp --prefix $(PREFIX)

clean:
	$(CARGO) clean
	rm -rf $(BUILD_DIR) $(DEMO_DIR) python/clamp/_clamp*.so
