format: sightline-scene 1
provenance:
  parameters: {[a]: b}
