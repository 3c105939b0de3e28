# 16 cells (the paper's Example 1 size): the initial configuration, a 4 x 4 plate.
format: cellsat-config
version: 1
catalog: default
cells:
  - {id: thr01, type: thruster, at: [0, 0, 0], orientation: {z: +z, x: +x}}
  - {id: thr02, type: thruster, at: [1, 0, 0], orientation: {z: +z, x: +x}}
  - {id: com01, type: communication, at: [2, 0, 0], orientation: {z: +z, x: +x}}
  - {id: ctl01, type: controller, at: [3, 0, 0]}
  - {id: cmp01, type: computation, at: [0, 1, 0]}
  - {id: nav01, type: navigation, at: [1, 1, 0]}
  - {id: thr03, type: thruster, at: [2, 1, 0], orientation: {z: +z, x: +x}}
  - {id: sol01, type: solar_panel, at: [3, 1, 0], orientation: {z: +x, x: +z}}
  - {id: ctl02, type: controller, at: [0, 2, 0]}
  - {id: com02, type: communication, at: [1, 2, 0], orientation: {z: +z, x: +x}}
  - {id: cmp02, type: computation, at: [2, 2, 0]}
  - {id: pwr01, type: power, at: [3, 2, 0]}
  - {id: nav02, type: navigation, at: [0, 3, 0]}
  - {id: sol02, type: solar_panel, at: [1, 3, 0], orientation: {z: +x, x: +z}}
  - {id: pwr02, type: power, at: [2, 3, 0]}
  - {id: thr04, type: thruster, at: [3, 3, 0], orientation: {z: +z, x: +x}}
arm: [{cell: ctl02, face: +z}, {cell: cmp02, face: +z}]
