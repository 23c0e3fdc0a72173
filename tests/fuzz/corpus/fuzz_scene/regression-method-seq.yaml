format: sightline-scene 1
occluders:
  - {id: wall, mesh: meshes/wall.ply, method: [x]}
