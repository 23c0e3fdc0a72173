"""Meshes and the occlusion boundary, against the CLI's boundary and classify commands and
against the ray-cast oracle."""

import numpy as np
import pytest

import sightline as sl
from conftest import DATASETS, EXP3, TARGET, run_cli, run_cli_json

PANEL = EXP3 / "scene" / "panel.ply"
POINTS = DATASETS / "examples" / "s_panel" / "points.csv"


def test_mesh_from_arrays_round_trips_through_a_file(tmp_path):
    # A unit tetrahedron, outward (counter-clockwise seen from outside).
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    t = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    mesh = sl.TriangleMesh(v, t)
    assert mesh.is_closed() and mesh.signed_volume() == pytest.approx(1 / 6)
    sl.write_mesh(tmp_path / "tet.ply", mesh)
    back = sl.read_mesh(tmp_path / "tet.ply")
    assert back.closed
    assert back.mesh.signed_volume() == pytest.approx(1 / 6)
    np.testing.assert_array_equal(np.sort(back.mesh.vertices, axis=0), np.sort(v, axis=0))
    assert "4 triangles" in repr(back.mesh)


def test_bad_triangle_index_is_an_input_error():
    with pytest.raises(sl.InputError, match="names vertex 7"):
        sl.TriangleMesh(np.zeros((3, 3)), [[0, 1, 7]])


def test_boundary_stats_match_the_cli(panel):
    cli = run_cli_json("boundary", "--mesh", PANEL, "--target", "0.02,0.01,1.8")
    b = sl.OcclusionBoundary([panel], TARGET)
    s = b.stats
    assert (s.components, s.front_faces, s.separating_faces, s.polygons, s.triangles) == (
        cli["components"], cli["front_faces"], cli["separating_faces"], cli["polygons"],
        cli["triangles"])


def test_visible_and_distance_match_cli_classify(panel):
    cli = run_cli_json("classify", "--mesh", PANEL, "--target", "0.02,0.01,1.8", "--points", POINTS)
    rows = cli["rows"]
    points = np.array([r["point"] for r in rows])
    b = sl.OcclusionBoundary([panel], TARGET)
    visible = b.visible(points)
    distance = b.distance(points)
    assert visible.dtype == bool and visible.shape == (len(rows),)
    np.testing.assert_array_equal(visible, [r["visible"] for r in rows])
    # The same library call on the same doubles: equal to the printed precision (JSON keeps 17
    # significant digits).
    np.testing.assert_array_equal(distance, [r["distance"] for r in rows])
    assert 0 < visible.sum() < len(rows)  # the grid has both kinds
    # One point gives scalars.
    assert b.visible(points[0]) == visible[0]
    assert b.distance(points[0]) == distance[0]


def test_visible_agrees_with_the_ray_cast_oracle(panel):
    rng = np.random.default_rng(7)
    points = rng.uniform([-0.8, -0.8, 0.3], [0.8, 0.8, 1.6], size=(2000, 3))
    b = sl.OcclusionBoundary([panel], TARGET)
    oracle = sl.LineOfSightOracle([panel])
    visible = b.visible(points)
    occluded = oracle.occluded(points, TARGET)
    # Points within a hair of the boundary may go either way; none of these is.
    far = b.distance(points) > 1e-6
    np.testing.assert_array_equal(visible[far], ~occluded[far])
    assert far.sum() > 1900


def test_boundary_input_errors_carry_the_cli_message(panel, tmp_path):
    missing = tmp_path / "missing.ply"
    cli = run_cli("boundary", "--mesh", missing, "--target", "0,0,1", check=False)
    assert cli.returncode != 0
    with pytest.raises(sl.FileError) as caught:
        sl.read_mesh(missing)
    assert isinstance(caught.value, sl.InputError) and isinstance(caught.value, ValueError)
    assert f"sightline: error: {caught.value}" in cli.stderr
    with pytest.raises(sl.InputError, match="radius"):
        sl.OcclusionBoundary([panel], TARGET, radius=-1.0)
    with pytest.raises(sl.InputError, match=r"\(N, 3\)"):
        sl.OcclusionBoundary([panel], TARGET).distance(np.zeros((4, 2)))


def test_surface_and_repr(panel):
    b = sl.OcclusionBoundary([panel], TARGET, caps=True)
    mesh, kinds, components = b.surface()
    assert len(kinds) == len(mesh) == len(components) == b.stats.triangles
    assert set(np.unique(kinds)) == {0, 1, 2}
    assert "OcclusionBoundary(1 occluders, 1 targets" in repr(b)
