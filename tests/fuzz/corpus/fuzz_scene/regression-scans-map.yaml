format: sightline-scene 1
provenance:
  scans: {a: b}
