"""The build backend's choice of the `gtsam` feature (python/build_backend.py), and that the
installed package was built the way the backend decides for this machine."""

import importlib.util

import clamp
import pytest

from conftest import REPO


@pytest.fixture()
def backend(monkeypatch):
    for name in ("CLAMP_PYTHON_GTSAM", "GTSAM_INCLUDE_DIR", "MATURIN_PEP517_ARGS"):
        monkeypatch.delenv(name, raising=False)
    spec = importlib.util.spec_from_file_location("build_backend", REPO / "python" / "build_backend.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_installed_package_matches_the_machine(backend):
    # `make test-python` installs with the backend's own choice: GTSAM present means the C++ side.
    assert clamp.HAS_GTSAM == backend._with_gtsam()


def test_gtsam_found_through_gtsam_include_dir(backend, monkeypatch, tmp_path):
    monkeypatch.setenv("GTSAM_INCLUDE_DIR", str(tmp_path))
    assert not backend._with_gtsam()
    (tmp_path / "gtsam").mkdir()
    (tmp_path / "gtsam" / "config.h").write_text("")
    assert backend._with_gtsam()


def test_forced_off_turns_default_features_off(backend, monkeypatch):
    import os

    monkeypatch.setenv("CLAMP_PYTHON_GTSAM", "0")
    monkeypatch.setenv("MATURIN_PEP517_ARGS", "--profile dev")
    backend._configure()
    assert os.environ["MATURIN_PEP517_ARGS"] == "--profile dev --no-default-features"


def test_forced_on_keeps_the_default_features(backend, monkeypatch, tmp_path):
    import os

    monkeypatch.setenv("CLAMP_PYTHON_GTSAM", "1")
    monkeypatch.setenv("GTSAM_INCLUDE_DIR", str(tmp_path))  # nothing there: forcing wins
    backend._configure()
    assert os.environ.get("MATURIN_PEP517_ARGS", "") == ""
