# 16 cells (the paper's Example 1 size)
format: cellsat-problem
version: 1
name: sat16
initial: initial.yaml
expected: expected.yaml
placement: free
