# The assembling cell after the paper (DESIGN §4); the built-in defaults of
# cellsat::ArmModel, which a test keeps equal to this file. See docs/input-formats.md.
format: cellsat-arm
version: 1
link_lengths: [1.0, 1.5, 1.5, 1.0]   # L1..L4, base end to moving end (unit: a cell side)
link_width: 0.4                      # side of the links' square cross-section
joint_limits_deg:
  roll: [-180, 180]                  # θ1 and θ5
  pitch: [-150, 150]                 # θ2, θ3 and θ4
approach: 0.2                        # separate / dock distance along the site normal
max_speed: 0.5                       # rad/s, every joint
max_accel: 0.5                       # rad/s², every joint
