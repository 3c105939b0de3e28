format: cellsat-scene
version: 1
