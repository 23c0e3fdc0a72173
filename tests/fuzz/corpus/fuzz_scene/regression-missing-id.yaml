format: sightline-scene 1
occluders:
  - mesh: meshes/wall.ply
