# Experiment 2 of the thesis (section 6.2, Tables 6.3-6.4): observing a target through a gap in
# a wall. A CRS A465 keeps a target behind a wall with a cut-out in sight. Nodes are screened to
# have the target in the field of view; the edges are weighted for occlusion only (thesis 6.2.3).
name: exp2_wall_gap
title: "Experiment 2: observing a target through a gap in a wall"
robot:
  urdf: ../robots/crs_a465/crs_a465.urdf
  mount: ../robots/crs_a465/mount.yaml
target: [0.9, 0.05, 0.5]      # [m] behind the wall
obstacles:
  - {id: floor, mesh: scene/floor.ply}
roadmap:
  nodes: 1000
  k: 800
  neighbours: joint           # eval --thesis runs it
  # Without --thesis eval runs its local form, joint-local: of each node's 8k nearest in joint
  # space (here every node), the k nearest whose sensor arc is at most 3 x chord + 5 mm, plus
  # bridges: edges' arc / chord 1.79 on average (the joint rule's 2.86) at the joint rule's
  # penalty; a bound of 2 costs 4% more penalty (bench/RESULTS.md). No joint cap (100 rad is
  # above the joint box's 12.4 rad diagonal).
  local: {max_arc_ratio: 3, max_joint_distance: 100}
  screen: fov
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
      - {id: wall, mesh: scene/wall.ply}
    scans: [scans/view_1.pcd, scans/view_2.pcd]
    queries: 100
    seed: 2009
    endpoints: any
    thesis:
      table: "6.4"          # the thesis's Table 6.4 repeats Table 6.2's difference, t and CI
      n: 100
      difference_mean: 1.134
      t: 8.0713
      df: 99
      t_crit: 1.984
      p: 1.69e-12
      ci95: 0.279
      edges: 590000
quick:
  nodes: 150
  k: 20
  queries: 4
