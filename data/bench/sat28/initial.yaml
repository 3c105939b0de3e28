# 28 cells (the paper's Example 2 size): the initial configuration, a 7 x 4 plate.
format: cellsat-config
version: 1
catalog: default
cells:
  - {id: sol01, type: solar_panel, at: [0, 0, 0], orientation: {z: +x, x: +z}}
  - {id: nav01, type: navigation, at: [1, 0, 0]}
  - {id: thr01, type: thruster, at: [2, 0, 0], orientation: {z: +z, x: +x}}
  - {id: sol02, type: solar_panel, at: [3, 0, 0], orientation: {z: +x, x: +z}}
  - {id: thr02, type: thruster, at: [4, 0, 0], orientation: {z: +z, x: +x}}
  - {id: ctl01, type: controller, at: [5, 0, 0]}
  - {id: cmp01, type: computation, at: [6, 0, 0]}
  - {id: ctl02, type: controller, at: [0, 1, 0]}
  - {id: nav02, type: navigation, at: [1, 1, 0]}
  - {id: sol03, type: solar_panel, at: [2, 1, 0], orientation: {z: +x, x: +z}}
  - {id: nav03, type: navigation, at: [3, 1, 0]}
  - {id: nav04, type: navigation, at: [4, 1, 0]}
  - {id: thr03, type: thruster, at: [5, 1, 0], orientation: {z: +z, x: +x}}
  - {id: pwr01, type: power, at: [6, 1, 0]}
  - {id: ctl03, type: controller, at: [0, 2, 0]}
  - {id: pwr02, type: power, at: [1, 2, 0]}
  - {id: cmp02, type: computation, at: [2, 2, 0]}
  - {id: pwr03, type: power, at: [3, 2, 0]}
  - {id: pwr04, type: power, at: [4, 2, 0]}
  - {id: sol04, type: solar_panel, at: [5, 2, 0], orientation: {z: +x, x: +z}}
  - {id: cmp03, type: computation, at: [6, 2, 0]}
  - {id: cmp04, type: computation, at: [0, 3, 0]}
  - {id: com01, type: communication, at: [1, 3, 0], orientation: {z: +z, x: +x}}
  - {id: thr04, type: thruster, at: [2, 3, 0], orientation: {z: +z, x: +x}}
  - {id: pwr05, type: power, at: [3, 3, 0]}
  - {id: cmp05, type: computation, at: [4, 3, 0]}
  - {id: com02, type: communication, at: [5, 3, 0], orientation: {z: +z, x: +x}}
  - {id: ctl04, type: controller, at: [6, 3, 0]}
arm: [{cell: nav02, face: +z}, {cell: nav03, face: +z}]
