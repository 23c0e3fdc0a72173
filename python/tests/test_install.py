"""`import sightline` from the build tree (these tests) and from an install: `cmake --install
--component python` puts the package in PREFIX/lib/pythonX.Y/site-packages."""

import os
import pathlib
import subprocess
import sys

import pytest

import sightline as sl


def test_imported_from_the_build_tree():
    build = os.environ.get("SIGHTLINE_BUILD_DIR")
    if build:
        assert pathlib.Path(sl.__file__).resolve().is_relative_to(pathlib.Path(build).resolve())
    assert sl.InputError.__mro__[1] is ValueError
    assert issubclass(sl.FileError, sl.InputError)
    assert "occlusion" in sl.__doc__.lower() or "visibility" in sl.__doc__.lower()
    assert sl.OcclusionBoundary.visible.__doc__


def test_imported_from_an_install(tmp_path):
    build = os.environ.get("SIGHTLINE_BUILD_DIR")
    site = os.environ.get("SIGHTLINE_PYTHON_INSTALL_DIR")
    if not build or not site:
        pytest.skip("SIGHTLINE_BUILD_DIR / SIGHTLINE_PYTHON_INSTALL_DIR not given (run from ctest)")
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", build, "--component", "python", "--prefix", str(prefix)],
                   check=True, capture_output=True, text=True)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(prefix / site)
    result = subprocess.run(
        [sys.executable, "-c",
         "import sightline, numpy; print(sightline.__file__); "
         "m = sightline.TriangleMesh(numpy.eye(3), [[0, 1, 2]]); print(len(m))"],
        capture_output=True, text=True, env=env, cwd=tmp_path, check=True)
    where, triangles = result.stdout.split()
    assert pathlib.Path(where).resolve().is_relative_to(prefix.resolve())
    assert triangles == "1"
