"""Ctrl-C during a long call: a SIGINT sent to a Python process building a large roadmap raises
KeyboardInterrupt there (not when the build is done, minutes later)."""

import os
import signal
import subprocess
import sys
import textwrap
import time

from conftest import EXP3, ROBOT

CHILD = textwrap.dedent(f"""
    import sys, time
    import sightline as sl
    robot = sl.load_robot({str(ROBOT / "crs_a465.urdf")!r}, {str(ROBOT / "mount.yaml")!r})
    env = sl.Environment([sl.Occluder("panel", sl.read_mesh({str(EXP3 / "scene" / "panel.ply")!r}).mesh)])
    checker = sl.CollisionChecker(robot.model, env, robot.allowed_collisions)
    phase = sys.argv[1]
    if phase == "weigh":
        roadmap = sl.build_roadmap(robot.model, checker, env, nodes=3000, k=20).roadmap
        view = sl.VisibilityTarget(sl.OcclusionBoundary(env.meshes, [0.02, 0.01, 1.8]))
    print("started", flush=True)
    begin = time.monotonic()
    try:
        if phase == "build":
            # Hours of work at this size: only the interrupt ends it.
            sl.build_roadmap(robot.model, checker, env, nodes=2_000_000, k=20)
        else:
            for _ in range(1000):
                sl.weigh_edges(roadmap, robot.model, view)
        print("finished", flush=True)
    except KeyboardInterrupt:
        print("KeyboardInterrupt", flush=True)
""")


def interrupt(phase, tmp_path):
    script = tmp_path / "child.py"
    script.write_text(CHILD)
    child = subprocess.Popen([sys.executable, str(script), phase], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=os.environ.copy())
    try:
        assert child.stdout.readline().strip() == "started"
        time.sleep(1.0)  # well inside the call
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=120)
        latency = time.monotonic() - sent
    finally:
        if child.poll() is None:
            child.kill()
    print(f"{phase}: KeyboardInterrupt {latency * 1000:.0f} ms after SIGINT")
    assert out.strip() == "KeyboardInterrupt", err
    assert child.returncode == 0, err
    return latency


def test_sigint_during_a_roadmap_build_raises_keyboard_interrupt(tmp_path):
    interrupt("build", tmp_path)


def test_sigint_during_parallel_edge_weighing_raises_keyboard_interrupt(tmp_path):
    interrupt("weigh", tmp_path)
