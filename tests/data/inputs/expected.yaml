# The expected shape for initial.yaml: a row along x; two positions take any cell of
# their type.
format: cellsat-config
version: 1
cells:
  - {id: c01, type: controller, at: [0, 0, 0]}
  - {type: power, at: [1, 0, 0]}
  - {type: thruster, at: [2, 0, 0], orientation: {z: +x}}
  - {id: s01, type: solar_panel, at: [-1, 0, 0], orientation: {z: -x, x: +y}}
