# Experiment 4 of the thesis (section 6.4, Tables 6.7-6.9): dynamic planning in a changing
# environment. The A465 of experiment 3 under three rectangular panels 20 cm beyond its reach;
# between trials 2 and 3 two panels move out towards the edges. Dynamic planner (no
# precomputation), occlusion and field of view, psi_max = 5 cm. Queries join random nodes that
# see the target (in view and in line of sight). The thesis reused experiment 3's roadmap; this
# dataset builds its own with the same parameters in its own workcell (no S panel).
name: exp4_moving_panels
title: "Experiment 4: dynamic planning in a changing environment"
robot:
  urdf: ../robots/crs_a465/crs_a465.urdf
  mount: ../robots/crs_a465/mount.yaml
target: [0.02, 0.01, 1.8]
obstacles:
  - {id: pillar, mesh: scene/pillar.ply}
  - {id: floor, mesh: scene/floor.ply}
  - {id: frame, mesh: scene/frame.ply}
roadmap:
  nodes: 5000
  k: 20
  neighbours: task
  screen: fov
  seed: 1
visibility:
  field_of_view: true
  epsilon: 0.01
  merge: 0.01
  lambda: 0.99
planner:
  kind: dynamic
  psi_max: 0.05               # [m]
trials:
  - name: "Trial 1"
    occluders: &panels_1_2
      - {id: panel_1, mesh: scene/trials_1_2/panel_1.ply}
      - {id: panel_2, mesh: scene/trials_1_2/panel_2.ply}
      - {id: panel_3, mesh: scene/trials_1_2/panel_3.ply}
    scans: &scans_1_2 [scans/trials_1_2/view_1.pcd, scans/trials_1_2/view_2.pcd]
    queries: 50
    iterations: 25
    seed: 1
    endpoints: visible
    thesis:
      table: "6.7"
      n: 13
      queries: 50
      outcomes: {success: 13, iteration_limit: 21, no_candidates: 16}
      aware: {penalty_mean: 0.0178, penalty_sd: 0.001}
      shortest: {penalty_mean: 0.213, penalty_sd: 0.022}
      difference_mean: 0.195
      difference_sd: 0.144
      t: 4.891
      df: 12
      t_crit: 1.782
      p: 1.857e-4
      ci95: 0.087
      query_s: 41.96
      iterations_mean: 7.92
  - name: "Trial 2"
    occluders: *panels_1_2
    scans: *scans_1_2
    queries: 100
    iterations: 50
    seed: 2
    endpoints: visible
    thesis:
      table: "6.8"
      n: 46
      queries: 100
      outcomes: {success: 46, iteration_limit: 37, no_candidates: 17}
      aware: {penalty_mean: 0.014, penalty_sd: 0.028}
      shortest: {penalty_mean: 0.134, penalty_sd: 0.122}
      difference_mean: 0.119
      difference_sd: 0.122
      t: 6.584
      df: 46
      t_crit: 1.679
      p: 2.11e-8
      ci95: 0.036
      query_s: 23.1
      iterations_mean: 3.7
  - name: "Trial 3"
    occluders:
      - {id: panel_1, mesh: scene/trial_3/panel_1.ply}
      - {id: panel_2, mesh: scene/trial_3/panel_2.ply}
      - {id: panel_3, mesh: scene/trial_3/panel_3.ply}
    scans: [scans/trial_3/view_1.pcd, scans/trial_3/view_2.pcd]
    queries: 100
    iterations: 50
    seed: 3
    endpoints: visible
    thesis:
      table: "6.9"
      n: 100
      queries: 100
      outcomes: {success: 100, iteration_limit: 0, no_candidates: 0}
      aware: {penalty_mean: 4.7e-4, penalty_sd: 4.7e-3}
      shortest: {penalty_mean: 0.041, penalty_sd: 0.014}
      difference_mean: 0.041
      difference_sd: 0.116
      t: 3.514
      df: 100
      t_crit: 1.660
      p: 3.33e-4
      ci95: 0.023
      query_s: 9.54
      iterations_mean: 1.75
      boundary_s: 0.0007
quick:
  nodes: 150
  k: 8
  queries: 3
