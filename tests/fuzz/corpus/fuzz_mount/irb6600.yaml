# sightline sensor mount
# ABB IRB 6600, thesis experiment 1 (simulation): "The simulated sensor is located at the robot's tool
# center point, and is aligned with the z-axis of the sixth link" (thesis 6.1.3). In this URDF that is
# tool0 itself (flange, +z out of the flange). Experiment 1 ignores the field of view ("field of view is
# not considered in this simulation", 6.1), so the frustum below is an estimate for FOV-aware runs.
base_link: base_link
sensor_link: tool0
camera_origin:
  xyz: [0.0, 0.0, 0.0]    # [m] in sensor_link's frame. Thesis 6.1.3: sensor at the tool centre point (no tool: the flange)
  rpy: [0.0, 0.0, 0.0]    # [rad] roll, pitch, yaw about fixed x, y, z. Thesis 6.1.3: optical axis = link-6 z = tool0 +z
field_of_view:
  horizontal: 1.081       # full angle [rad]. Estimated (thesis gives none): same camera as the A465 mount, 1/3" CCD, 4 mm lens
  vertical: 0.846         # full angle [rad]. Estimated, 4:3 image
range:
  near: 0.05              # [m]. Estimated
  far: 10.0               # [m]. Estimated, not limiting: the car body stands beside a robot of 2.55 m reach
