"""The package's PEP 517 build backend: maturin's, with the Cargo features chosen for this machine.

The native module is built with the `gtsam` feature (GTSAM's optimisers and FCL, the C++ side)
when GTSAM 4.2's headers are found where the `clamp` crate's build script looks for them
(GTSAM_INCLUDE_DIR if set, else /usr/include and /usr/local/include), and as pure Rust
otherwise. CLAMP_PYTHON_GTSAM=1 or 0 forces the choice. Anything in MATURIN_PEP517_ARGS (for
example `--profile dev`) is passed on.
"""

import os
from pathlib import Path

import maturin


def _with_gtsam() -> bool:
    forced = os.environ.get("CLAMP_PYTHON_GTSAM")
    if forced is not None:
        return forced not in ("0", "", "off", "no", "false")
    explicit = os.environ.get("GTSAM_INCLUDE_DIR")
    places = [explicit] if explicit else ["/usr/include", "/usr/local/include"]
    return any((Path(p) / "gtsam" / "config.h").exists() for p in places)


def _configure() -> None:
    args = os.environ.get("MATURIN_PEP517_ARGS", "")
    if not _with_gtsam() and "--no-default-features" not in args:
        os.environ["MATURIN_PEP517_ARGS"] = (args + " --no-default-features").strip()


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    _configure()
    return maturin.build_wheel(wheel_directory, config_settings, metadata_directory)


def build_editable(wheel_directory, config_settings=None, metadata_directory=None):
    _configure()
    return maturin.build_editable(wheel_directory, config_settings, metadata_directory)


def build_sdist(sdist_directory, config_settings=None):
    return maturin.build_sdist(sdist_directory, config_settings)


def get_requires_for_build_wheel(config_settings=None):
    return maturin.get_requires_for_build_wheel(config_settings)


def get_requires_for_build_editable(config_settings=None):
    return maturin.get_requires_for_build_editable(config_settings)


def get_requires_for_build_sdist(config_settings=None):
    return maturin.get_requires_for_build_sdist(config_settings)

# No prepare_metadata_for_build_* hooks: pip then takes the metadata from the wheel it builds.
# maturin's own metadata hook passes MATURIN_PEP517_ARGS to a subcommand that refuses build
# options such as `--profile dev`.
