format: sightline-scene 1
provenance:
  scans: [5]
