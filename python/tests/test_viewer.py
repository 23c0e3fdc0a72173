"""The viewer page from Python: the same writer as `sightline view`."""

import json
import re

import numpy as np
import pytest

import sightline as sl
from conftest import TARGET

pytestmark = pytest.mark.skipif(not hasattr(sl, "write_viewer"),
                                reason="built without apps/viewer")


def write(tmp_path, robot, **kwargs):
    out = tmp_path / "view.html"
    try:
        sl.write_viewer(out, robot.model, **kwargs)
    except sl.FileError as e:
        if "three" in str(e):
            pytest.skip(f"three.js not installed: {e}")
        raise
    return out


def test_page_shows_the_path(tmp_path, robot, panel, roadmap):
    boundary = sl.OcclusionBoundary([panel], TARGET)
    q = roadmap.configurations[:3]
    out = write(tmp_path, robot, occluders=[panel], boundary=boundary, roadmap=roadmap,
                paths=[sl.ViewerPath("plan", q)], title="from python")
    page = out.read_text()
    assert page.startswith("<!DOCTYPE html>") or page.lstrip().lower().startswith("<!doctype html")
    assert "from python" in page and "sightline-viewer" in page


def test_bad_path_is_refused_and_nothing_written(tmp_path, robot):
    out = tmp_path / "view.html"
    with pytest.raises(sl.InputError):
        sl.write_viewer(out, robot.model, paths=[sl.ViewerPath("bad", np.zeros((2, 5)))])
    assert not out.exists()
