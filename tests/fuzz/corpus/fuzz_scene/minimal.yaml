format: sightline-scene 1
occluders:
  - id: wall
    mesh: meshes/wall.ply
obstacles:
  - id: floor
    mesh: meshes/floor.ply
targets:
  - [0.90000000000000002, 0.050000000000000003, 0.5]
provenance:
  scans:
    []
  parameters:
    {}
