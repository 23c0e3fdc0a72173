"""From recorded scans to a planned path in the 3D viewer: scans_to_path.py [DATASETS] [OUT]"""
import pathlib, sys
import sightline as sl
data, out = (pathlib.Path(a) for a in (sys.argv + ["datasets", "."])[1:3])
target = [0.02, 0.01, 1.8]  # [m] what the camera must keep in sight
scene = sl.build_scene(sorted((data / "exp3_s_channel/scans").glob("*.pcd")), targets=target)
scene.write(out / "cell")  # a scene folder, as `sightline scene build -o cell` writes it
robot = sl.load_robot(data / "robots/crs_a465/crs_a465.urdf", data / "robots/crs_a465/mount.yaml")
pillar = sl.Occluder("pillar", sl.read_mesh(data / "exp3_s_channel/scene/pillar.ply").mesh)
env = scene.environment(extra=[pillar])  # every scanned object, the octree and the pillar
checker = sl.CollisionChecker(robot.model, env, robot.allowed_collisions)
roadmap = sl.build_roadmap(robot.model, checker, env, nodes=300, k=10,
                           screen=sl.ScreenKind.field_of_view, target=target).roadmap
view = sl.VisibilityTarget(boundary := sl.OcclusionBoundary(scene.occluders, target))
start, *_, goal = max(roadmap.components(), key=len)
answer = sl.answer_query(roadmap, robot.model, checker, view, start, goal,
                         weights=sl.weigh_edges(roadmap, robot.model, view))
print(answer.path.status.name, answer.path.nodes, f"psi = {answer.path.psi:.3f} m")
sl.write_viewer(out / "path.html", robot.model, occluders=scene.occluders, boundary=boundary,
                roadmap=roadmap, paths=[sl.ViewerPath("plan", sl.time_path(robot.model, answer))])
