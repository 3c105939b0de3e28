# 28 cells (the paper's Example 2 size): the expected configuration, a satellite with a 3 x 3 x 2 core.
# Cells without an id may be filled by any cell of their type.
format: cellsat-config
version: 1
catalog: default
cells:
  - {id: ctl01, type: controller, at: [0, 0, 0]}
  - {type: controller, at: [1, 0, 0]}
  - {type: controller, at: [2, 0, 0]}
  - {type: controller, at: [0, 1, 0]}
  - {type: computation, at: [1, 1, 0]}
  - {type: computation, at: [2, 1, 0]}
  - {type: computation, at: [0, 2, 0]}
  - {type: computation, at: [1, 2, 0]}
  - {type: computation, at: [2, 2, 0]}
  - {type: navigation, at: [0, 0, 1]}
  - {type: navigation, at: [1, 0, 1]}
  - {type: navigation, at: [2, 0, 1]}
  - {type: navigation, at: [0, 1, 1]}
  - {type: power, at: [1, 1, 1]}
  - {type: power, at: [2, 1, 1]}
  - {type: power, at: [0, 2, 1]}
  - {type: power, at: [1, 2, 1]}
  - {type: power, at: [2, 2, 1]}
  - {type: thruster, at: [0, 0, -1], orientation: {z: -z, x: +x}}
  - {type: thruster, at: [1, 0, -1], orientation: {z: -z, x: +x}}
  - {type: thruster, at: [2, 0, -1], orientation: {z: -z, x: +x}}
  - {type: thruster, at: [0, 1, -1], orientation: {z: -z, x: +x}}
  - {type: communication, at: [0, 0, 2], orientation: {z: +z, x: +x}}
  - {type: communication, at: [2, 0, 2], orientation: {z: +z, x: +x}}
  - {type: solar_panel, at: [1, -1, 0], orientation: {z: +z, x: +x}}
  - {type: solar_panel, at: [1, -1, 1], orientation: {z: +z, x: +x}}
  - {type: solar_panel, at: [1, 3, 0], orientation: {z: +z, x: +x}}
  - {type: solar_panel, at: [1, 3, 1], orientation: {z: +z, x: +x}}
