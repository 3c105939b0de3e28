# A valid initial configuration: an L of four cells around the controller.
format: cellsat-config
version: 1
catalog: default
cells:
  - {id: c01, type: controller, at: [0, 0, 0]}
  - {id: p01, type: power, at: [1, 0, 0]}
  - {id: t01, type: thruster, at: [0, 1, 0], orientation: {z: +y}}
  - {id: s01, type: solar_panel, at: [-1, 0, 0], orientation: {z: +x, x: +z}}
arm: [{cell: c01, face: +z}, {cell: p01, face: +z}]
