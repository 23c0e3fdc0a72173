format: sightline-scene 1
provenance: 5
