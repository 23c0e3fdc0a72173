"""Shared fixtures: the repository's datasets, the sightline CLI to compare against, and the
experiment-3 workcell (CRS A465, the S-channel panel, the pillar)."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import sightline as sl

SOURCE = pathlib.Path(os.environ.get("SIGHTLINE_SOURCE_DIR",
                                     pathlib.Path(__file__).resolve().parents[2]))
DATASETS = SOURCE / "datasets"
ROBOT = DATASETS / "robots" / "crs_a465"
EXP3 = DATASETS / "exp3_s_channel"
TARGET = np.array([0.02, 0.01, 1.8])


def cli_path():
    cli = os.environ.get("SIGHTLINE_CLI")
    if not cli or not pathlib.Path(cli).exists():
        pytest.skip("SIGHTLINE_CLI (the sightline executable) not given")
    return cli


def run_cli(*args, check=True):
    """Runs `sightline ARGS`; returns the CompletedProcess (text)."""
    result = subprocess.run([cli_path(), *map(str, args)], capture_output=True, text=True,
                            timeout=600)
    if check and result.returncode != 0:
        raise AssertionError(f"sightline {' '.join(map(str, args))} failed:\n{result.stderr}")
    return result


def run_cli_json(*args):
    return json.loads(run_cli(*args, "--json").stdout)


def robot_args():
    return ["--robot", ROBOT / "crs_a465.urdf", "--mount", ROBOT / "mount.yaml"]


@pytest.fixture(scope="session")
def robot():
    return sl.load_robot(ROBOT / "crs_a465.urdf", ROBOT / "mount.yaml")


@pytest.fixture(scope="session")
def panel():
    return sl.Occluder("panel", sl.read_mesh(EXP3 / "scene" / "panel.ply").mesh)


@pytest.fixture(scope="session")
def environment(panel):
    pillar = sl.Occluder("pillar", sl.read_mesh(EXP3 / "scene" / "pillar.ply").mesh)
    return sl.Environment([panel, pillar])


@pytest.fixture(scope="session")
def checker(robot, environment):
    return sl.CollisionChecker(robot.model, environment, robot.allowed_collisions)


# The roadmap of the comparisons: small enough to build in a few seconds.
ROADMAP = dict(nodes=200, k=8, seed=3)


@pytest.fixture(scope="session")
def cli_roadmap(tmp_path_factory):
    """The roadmap `sightline roadmap build` writes for ROADMAP (panel + pillar, fov screen)."""
    out = tmp_path_factory.mktemp("cli") / "cell.slr"
    run_cli("roadmap", "build", *robot_args(), "--env", EXP3 / "scene" / "panel.ply",
            "--env", EXP3 / "scene" / "pillar.ply", "--nodes", ROADMAP["nodes"], "--k", ROADMAP["k"],
            "--seed", ROADMAP["seed"], "--screen", "fov", "--target", "0.02,0.01,1.8", "-o", out)
    return out


@pytest.fixture(scope="session")
def roadmap(robot, checker, environment):
    return sl.build_roadmap(robot.model, checker, environment, **ROADMAP,
                            screen=sl.ScreenKind.field_of_view, target=TARGET).roadmap
