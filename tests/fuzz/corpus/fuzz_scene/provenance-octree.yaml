format: sightline-scene 1
occluders:
  - id: wall
    mesh: meshes/wall.ply
    method: slab
  - id: panel
    mesh: meshes/panel.ply
    method: hull
obstacles:
  - id: floor
    mesh: meshes/floor.ply
    method: slab
octree: octree.bt
targets:
  - [0.90000000000000002, 0.050000000000000003, 0.5]
  - [0.80000000000000004, -0.10000000000000001, 0.40000000000000002]
provenance:
  scans:
    - file: ../scans/view_1.pcd
      pose: [-0.59999999999999998, 0.29999999999999999, 0.80000000000000004, 0.37667813243553455, -0.48262016968349009, 0.62331421914983831, -0.48648817104343317]
    - file: ../scans/view_2.pcd
      pose: [0, 0, 0, 1, 0, 0, 0]
  parameters:
    cluster_tolerance: 0.03
    remove_planes: true
    voxel: 0.01
