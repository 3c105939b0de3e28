format: cellsat-problem
version: 1
initial: meshes
expected: expected.yaml
