format: sightline-scene 1
occluders:
  - id: sheet
    mesh: meshes/open.ply
    method: hull
targets:
  - [0.2, 0.2, 1.0]
