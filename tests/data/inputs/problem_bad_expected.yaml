format: cellsat-problem
version: 1
name: bad expected id
initial: initial.yaml
expected: expected_unknown_id.yaml
