# A valid problem over two configuration files.
format: cellsat-problem
version: 1
description: rebuild the L into a row
initial: initial.yaml
expected: expected.yaml
placement: fixed
