# Experiment 3 of the thesis (section 6.3, Tables 6.5-6.6): observing a target through a narrow
# channel. A CRS A465 looks up through a 70 x 70 cm panel with a squared-off "S" cut-out (15 cm
# outer channels, 10 cm middle) at a target 1.8 m above its base; a pillar on +Y (the camera
# bracket) and the frame that holds the panel are obstacles only (the frame is transparent).
# Static planner, occlusion and field of view.
name: exp3_s_channel
title: "Experiment 3: observing a target through a narrow channel"
robot:
  urdf: ../robots/crs_a465/crs_a465.urdf
  mount: ../robots/crs_a465/mount.yaml
target: [0.02, 0.01, 1.8]     # [m] 1.8 m above the base (offset 1-2 cm off the panel's symmetry planes)
obstacles:                    # collision only
  - {id: pillar, mesh: scene/pillar.ply}
  - {id: floor, mesh: scene/floor.ply}
  - {id: frame, mesh: scene/frame.ply}
roadmap:
  nodes: 5000
  k: 20
  neighbours: task            # sensor-position neighbours (thesis 6.3.3); eval runs local unless --thesis
  screen: fov                 # every node has the target in its field of view
  seed: 1
visibility:
  field_of_view: true
  epsilon: 0.01               # [m]
  merge: 0.01
  lambda: 0.99
planner:
  kind: static
trials:
  - name: "100 random queries"
    occluders:                # the ground-truth scene; scans/ hold what a user would have recorded
      - {id: panel, mesh: scene/panel.ply}
    scans: [scans/view_1.pcd, scans/view_2.pcd, scans/view_3.pcd]
    queries: 100
    seed: 2009
    endpoints: any            # random node pairs of the roadmap's largest component
    thesis:
      table: "6.6"
      n: 100
      aware: {penalty_mean: 0.713, penalty_sd: 1.024}
      shortest: {penalty_mean: 4.100, penalty_sd: 2.562}
      difference_mean: 3.387
      t: 14.267
      df: 99
      t_crit: 1.984
      p: 9.356e-26
      ci95: 0.471
      edges: 208176
      precompute_s: 93960       # 26.1 h
      per_edge_s: 0.45
      query_s: 0.6
quick:                        # --quick: a small run for tests
  nodes: 150
  k: 8
  queries: 4
