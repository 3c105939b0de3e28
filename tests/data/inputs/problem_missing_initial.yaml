format: cellsat-problem
version: 1
initial: no_such_initial.yaml
expected: expected.yaml
