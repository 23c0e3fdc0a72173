"""Scene building from PCD scans, against `sightline scene build` on experiment 3's scans: the
same objects and meshes, the same scene folder."""

import numpy as np
import pytest

import sightline as sl
from conftest import EXP3, TARGET, run_cli

SCANS = [EXP3 / "scans" / f"view_{i}.pcd" for i in (1, 2, 3)]


@pytest.fixture(scope="module")
def built():
    return sl.build_scene(SCANS, targets=TARGET)


def test_scans_load(built):
    scan = sl.load_pcd(SCANS[0])
    assert scan.points.shape[1] == 3 and scan.height > 1
    assert scan.X_WS.shape == (4, 4)
    with pytest.raises(sl.FileError):
        sl.load_pcd(EXP3 / "scans" / "missing.pcd")


def test_scene_build_matches_the_cli(built, tmp_path):
    cli_dir = tmp_path / "cli"
    py_dir = tmp_path / "py"
    run_cli("scene", "build", *[a for s in SCANS for a in ("--scan", s)], "--target",
            "0.02,0.01,1.8", "-o", cli_dir)
    built.write(py_dir)
    cli = sl.read_scene_folder(cli_dir)
    py = sl.read_scene_folder(py_dir)
    assert [o.id for o in py.occluders] == [o.id for o in cli.occluders]
    assert [o.id for o in py.obstacles] == [o.id for o in cli.obstacles]
    assert len(py.occluders) >= 1
    for a, b in zip(py.occluders + py.obstacles, cli.occluders + cli.obstacles):
        np.testing.assert_array_equal(a.mesh.vertices, b.mesh.vertices)
        np.testing.assert_array_equal(a.mesh.triangles, b.mesh.triangles)
    np.testing.assert_array_equal(py.targets, cli.targets)
    assert py.methods == cli.methods
    # The folder's files are the CLI's, byte for byte.
    for f in sorted(p.relative_to(cli_dir) for p in cli_dir.rglob("*") if p.is_file()):
        assert (py_dir / f).read_bytes() == (cli_dir / f).read_bytes(), f
    # And the folder works as an environment.
    env = sl.environment_of(scene=py_dir)
    assert env.has_octree and len(env.meshes) == len(py.occluders) + len(py.obstacles)


def test_built_scene_objects(built):
    assert built.report.scans == 3
    assert all(o.occluder.mesh.is_closed() for o in built.objects)
    assert len(built.occluders) == sum(o.occludes for o in built.objects)
    env = built.environment()
    assert env.has_octree and len(env.meshes) == len(built.objects)


def test_bad_options_carry_the_cli_message(tmp_path):
    config = tmp_path / "build.yaml"
    config.write_text("voxel: -1\n")
    with pytest.raises(sl.InputError) as caught:
        sl.SceneBuildOptions.from_config(config)
    cli = run_cli("scene", "build", "--config", config, "--scan", SCANS[0], "-o", tmp_path / "s",
                  check=False)
    assert cli.returncode != 0
    assert f"sightline: error: {caught.value}" in cli.stderr
    options = sl.SceneBuildOptions()
    options.voxel = -1.0
    with pytest.raises(sl.InputError, match="voxel"):
        sl.build_scene(SCANS[:1], options)
