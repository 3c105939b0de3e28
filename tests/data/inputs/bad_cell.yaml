format: cellsat-config
version: 1
cells:
  - {id: c01, type: controller, at: [0, 0, 0]}
  - {id: p01, type: powr, at: [1, 0, 0]}
