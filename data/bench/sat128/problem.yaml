# 128 cells (the paper's Example 3 size)
format: cellsat-problem
version: 1
name: sat128
initial: initial.yaml
expected: expected.yaml
placement: free
