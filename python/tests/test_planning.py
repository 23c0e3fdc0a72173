"""Robot, roadmaps, motion visibility and the planners, against the CLI on experiment 3's
workcell: the same forward kinematics, the same roadmap (equal, and the same file bytes), the
same edge weights, the same planned paths."""

import json

import numpy as np
import pytest

import sightline as sl
from conftest import EXP3, ROADMAP, TARGET, robot_args, run_cli, run_cli_json

PANEL = EXP3 / "scene" / "panel.ply"
PILLAR = EXP3 / "scene" / "pillar.ply"
ENV_ARGS = ["--env", PANEL, "--env", PILLAR]


def q_text(q):
    return ",".join(repr(float(x)) for x in q)


def test_forward_kinematics_matches_cli_fk(robot):
    q = np.array([0.1, 0.3, 0.5, -0.2, 0.2, 0.4])
    cli = run_cli_json("fk", *robot_args(), "--q", q_text(q))
    X = robot.model.sensor_pose(q)
    assert X.shape == (4, 4)
    np.testing.assert_allclose(X[:3, 3], cli["sensor"]["position"] if "sensor" in cli
                               else cli["position"], rtol=0, atol=1e-12)
    assert robot.model.dof == 6 and len(robot.model.joint_names) == 6
    assert "dof=6" in repr(robot.model)


def test_configuration_errors(robot):
    with pytest.raises(sl.InputError, match="joint_1.*outside"):
        robot.model.check_configuration(np.array([9.0, 0, 0, 0, 0, 0]))
    with pytest.raises(sl.InputError):
        robot.model.sensor_pose(np.zeros(5))


def test_malformed_mount_file_message_matches_the_cli(tmp_path):
    mount = tmp_path / "mount.yaml"
    mount.write_text("sensor_link: tool0\nfield_of_view: {horizontal: -1, vertical: 0.8}\n")
    urdf = EXP3.parent / "robots" / "crs_a465" / "crs_a465.urdf"
    cli = run_cli("fk", "--robot", urdf, "--mount", mount, "--q", "0,0,0,0,0,0", check=False)
    with pytest.raises(sl.InputError) as caught:
        sl.load_robot(urdf, mount)
    assert cli.returncode != 0
    assert f"sightline: error: {caught.value}" in cli.stderr


def test_missing_mount_file_message_matches_the_cli(tmp_path):
    missing = tmp_path / "mount.yaml"
    urdf = EXP3.parent / "robots" / "crs_a465" / "crs_a465.urdf"
    cli = run_cli("fk", "--robot", urdf, "--mount", missing, "--q", "0,0,0,0,0,0", check=False)
    with pytest.raises(sl.InputError) as caught:
        sl.load_robot(urdf, missing)
    assert f"sightline: error: {caught.value}" in cli.stderr


def test_roadmap_is_the_clis(roadmap, cli_roadmap, robot, environment, tmp_path):
    cli = sl.load_roadmap(cli_roadmap, robot.model, environment)
    assert roadmap == cli
    np.testing.assert_array_equal(roadmap.configurations, cli.configurations)
    np.testing.assert_array_equal(roadmap.edges, cli.edges)
    assert roadmap.configurations.shape == (ROADMAP["nodes"], 6)
    assert roadmap.parameters.screen == cli.parameters.screen
    # Saved, it is the same file byte for byte.
    sl.save_roadmap(tmp_path / "py.slr", roadmap)
    assert (tmp_path / "py.slr").read_bytes() == cli_roadmap.read_bytes()
    assert sl.load_roadmap(tmp_path / "py.slr") == roadmap


def test_roadmap_in_another_scene_is_refused_as_the_cli_refuses_it(cli_roadmap, robot):
    cli = run_cli("plan", *robot_args(), "--roadmap", cli_roadmap, "--mesh", PANEL,
                  "--target", "0.02,0.01,1.8", "--start-node", 0, "--goal-node", 1,
                  "-o", cli_roadmap.parent / "refused.json", check=False)
    assert cli.returncode != 0
    with pytest.raises(sl.InputError) as caught:
        sl.load_roadmap(cli_roadmap, robot.model, sl.Environment())
    assert f"sightline: error: {caught.value}" in cli.stderr


def endpoints(roadmap):
    largest = max(roadmap.components(), key=len)
    return int(largest[0]), int(largest[-1])


@pytest.fixture(scope="module")
def view(panel):
    return sl.VisibilityTarget(sl.OcclusionBoundary([panel], TARGET), sl.LineOfSightOracle([panel]))


def test_evaluate_motion_matches_cli_motion(roadmap, robot, view):
    q = roadmap.configurations
    a, b = endpoints(roadmap)
    for qa, qb in [(q[a], q[b]), (q[0], q[1])]:
        cli = run_cli_json("motion", *robot_args(), "--mesh", PANEL, "--target", "0.02,0.01,1.8",
                           "--from", q_text(qa), "--to", q_text(qb))
        mv = sl.evaluate_motion(robot.model, view, qa, qb)
        assert (mv.w_occ, mv.w_dist, mv.weight, mv.longest_loss) == (
            cli["w_occ"], cli["w_dist"], cli["weight"], cli["longest_loss"])
        assert [s.label.name for s in mv.segments] == [s["label"] for s in cli["segments"]]


@pytest.mark.parametrize("planner", ["static", "dynamic", "shortest"])
def test_planned_path_is_the_clis(planner, roadmap, cli_roadmap, robot, checker, view, tmp_path):
    start, goal = endpoints(roadmap)
    out = tmp_path / "path.json"
    weights_file = tmp_path / "cell.weights"
    run_cli("plan", *robot_args(), "--roadmap", cli_roadmap, "--mesh", PANEL, *ENV_ARGS,
            "--target", "0.02,0.01,1.8", "--start-node", start, "--goal-node", goal,
            "--planner", planner, "--weights", weights_file, "-o", out)
    cli = json.loads(out.read_text())
    weights = sl.weigh_edges(roadmap, robot.model, view) if planner == "static" else None
    options = sl.PlanQueryOptions(planner=getattr(sl.Planner, planner))
    answer = sl.answer_query(roadmap, robot.model, checker, view, start, goal, weights=weights,
                             options=options)
    path = answer.path
    assert path.status.name == cli["status"]
    assert path.nodes.tolist() == cli["nodes"]
    assert (path.w_occ, path.w_dist, path.psi) == (cli["w_occ"], cli["w_dist"], cli["psi"])
    assert answer.configurations.shape == (len(cli["nodes"]), 6)
    # The path file's timed trajectory is time_path's.
    timed = sl.time_path(robot.model, answer)
    samples = cli["trajectory"]["samples"]
    assert timed.duration == cli["trajectory"]["duration"]
    assert timed.waypoint_times == cli["trajectory"]["waypoint_times"]
    np.testing.assert_array_equal(timed.t, [s["t"] for s in samples])
    np.testing.assert_array_equal(timed.q, [s["positions"] for s in samples])
    np.testing.assert_array_equal(timed.qd, [s["velocities"] for s in samples])
    assert [label.name for label in timed.labels] == [s["label"] for s in samples]
    if planner == "static":
        # The CLI's cached weights are ours.
        np.testing.assert_array_equal(sl.load_edge_weights(weights_file).weights(), weights.weights())
        assert len(weights) == roadmap.edge_count


def test_planners_directly(roadmap, robot, view):
    start, goal = endpoints(roadmap)
    weights = sl.weigh_edges(roadmap, robot.model, view, threads=1)
    static = sl.static_plan(roadmap, weights, start, goal)
    assert static.status == sl.PlanStatus.success and static.nodes[0] == start
    assert static.nodes[-1] == goal and len(static.motions) == len(static.nodes) - 1
    shortest = sl.static_plan(roadmap, weights, start, goal, sl.PathCriterion.joint_length)
    # Dijkstra on the mixed weight loses no more sight than the shortest path.
    assert static.w_occ <= shortest.w_occ + 1e-12
    assert sl.shortest_plan(roadmap, robot.model, view, start, goal).nodes.tolist() == \
        shortest.nodes.tolist()
    dynamic = sl.dynamic_plan(roadmap, robot.model, view, start, goal, psi_max=0.05)
    # Whatever its status (no path keeps psi under 5 cm here), the best path seen is returned.
    assert dynamic.status != sl.PlanStatus.no_path
    assert (dynamic.nodes[0], dynamic.nodes[-1]) == (start, goal)
    assert dynamic.psi == sl.longest_loss(dynamic.motions)
    assert sl.longest_loss(static.motions) == pytest.approx(static.psi)
    with pytest.raises(sl.InputError, match="goal 100000"):
        sl.static_plan(roadmap, weights, start, 100000)


def test_progress_exceptions_stop_the_build(robot, checker, environment):
    calls = []

    def progress(stage, done, total):
        calls.append(stage)
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        sl.build_roadmap(robot.model, checker, environment, nodes=5000, k=8, progress=progress)
    assert len(calls) == 1


def test_long_calls_release_the_gil(robot, checker, environment):
    import threading
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(1)
            done.wait(0.001)

    t = threading.Thread(target=count)
    t.start()
    try:
        ticks_before = len(ticks)
        r = sl.build_roadmap(robot.model, checker, environment, nodes=400, k=8, seed=11, threads=1)
        ticks_during = len(ticks) - ticks_before
    finally:
        done.set()
        t.join()
    assert r.stats.nodes == 400
    # Held, the counter could not tick at all while the build runs (hundreds of milliseconds).
    assert ticks_during >= 5


def test_poses_are_4x4_arrays_and_bad_ones_are_refused(robot):
    X_LC = robot.model.mount.X_LC
    assert X_LC.shape == (4, 4)
    np.testing.assert_array_equal(X_LC[3], [0, 0, 0, 1])
    mount = sl.SensorMount()
    mount.X_LC = np.eye(4)
    with pytest.raises(sl.InputError, match="rigid transform"):
        mount.X_LC = 2 * np.eye(4)
    poses = robot.model.link_poses(np.zeros(6))
    assert poses.shape == (len(robot.model.link_names), 4, 4)
    np.testing.assert_allclose(poses @ np.array([0, 0, 0, 1.0]), np.broadcast_to(
        [0, 0, 0, 1.0], (len(poses), 4)) + np.pad(poses[:, :3, 3], ((0, 0), (0, 1))))
