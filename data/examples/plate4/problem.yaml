# The smallest example: a 2 x 2 plate of controllers becomes a bar of four along x.
# The paper planner melts the plate into its intermediate comb and grows the bar from it;
# cells of one type are interchangeable, so the expected cells name no ids.
format: cellsat-problem
version: 1
name: plate4
initial:
  format: cellsat-config
  version: 1
  catalog: default
  cells:
    - {id: a, type: controller, at: [0, 0, 0]}
    - {id: b, type: controller, at: [1, 0, 0]}
    - {id: c, type: controller, at: [0, 1, 0]}
    - {id: d, type: controller, at: [1, 1, 0]}
  arm: [{cell: a, face: +z}, {cell: d, face: +z}]
expected:
  format: cellsat-config
  version: 1
  catalog: default
  cells:
    - {type: controller, at: [0, 0, 0]}
    - {type: controller, at: [1, 0, 0]}
    - {type: controller, at: [2, 0, 0]}
    - {type: controller, at: [3, 0, 0]}
placement: free
