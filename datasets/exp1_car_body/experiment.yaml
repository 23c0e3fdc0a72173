# Experiment 1 of the thesis (section 6.1, Tables 6.1-6.2): an automobile assembly scenario. An
# ABB IRB 6600 beside a car body must keep a target inside it in sight through the window and
# door openings. Static planner, occlusion only (the thesis ignored the field of view here).
name: exp1_car_body
title: "Experiment 1: an automobile assembly scenario"
robot:
  urdf: ../robots/abb_irb6600/irb6600.urdf
  mount: ../robots/abb_irb6600/mount.yaml
target: [2.1, 0.3, 0.8]       # [m] inside the car body
obstacles:
  - {id: shop_floor, mesh: scene/shop_floor.ply}
roadmap:
  nodes: 1000
  k: 100
  neighbours: joint           # configuration-space neighbours (thesis 6.1.3); eval --thesis runs it
  # Without --thesis eval runs its local form, joint-local: of each node's 8k nearest in joint
  # space, the k nearest whose sensor arc is at most 2 x chord + 5 mm, plus bridges. No joint
  # cap (100 rad is above the joint box's 17.3 rad diagonal): the ranking keeps edges short, and
  # the default 2 rad cap leaves 3-16 edges per node at 1000 nodes (bench/RESULTS.md, session 8).
  local: {max_arc_ratio: 2, max_joint_distance: 100}
  screen: none
  seed: 1
visibility:
  field_of_view: false
  epsilon: 0.01
  merge: 0.01
  lambda: 0.99
planner:
  kind: static
trials:
  - name: "100 random queries"
    occluders:
      - {id: floor, mesh: scene/floor.ply}
      - {id: roof, mesh: scene/roof.ply}
      - {id: left, mesh: scene/left.ply}
      - {id: right, mesh: scene/right.ply}
      - {id: front, mesh: scene/front.ply}
      - {id: back, mesh: scene/back.ply}
    scans: [scans/view_1.pcd, scans/view_2.pcd, scans/view_3.pcd, scans/view_4.pcd]
    queries: 100
    seed: 2009
    endpoints: any
    thesis:
      table: "6.2"
      n: 100
      aware: {length_mean: 8.282, length_sd: 3.816, penalty_mean: 0.842, penalty_sd: 0.740}
      shortest: {length_mean: 4.397, length_sd: 1.555, penalty_mean: 1.976, penalty_sd: 1.547}
      difference_mean: 1.134
      difference_sd: 1.406
      t: 8.071
      df: 99
      t_crit: 1.660
      p: 8.44e-13
      ci95: 0.279
      edges: 113000
quick:
  nodes: 60
  k: 6
  queries: 4
perception:                   # the car body's walls touch: split the cluster into planar parts
  remove_planes: false        # its walls are larger than a support plane
  split_planar_clusters: true
  min_cluster_size: 100
  voxel: 0.03                 # [m] the openings are 40 cm and more; finer meshes slow collision checks
