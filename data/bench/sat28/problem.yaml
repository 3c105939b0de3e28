# 28 cells (the paper's Example 2 size)
format: cellsat-problem
version: 1
name: sat28
initial: initial.yaml
expected: expected.yaml
placement: free
