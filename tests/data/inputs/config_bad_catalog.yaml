format: cellsat-config
version: 1
catalog: catalog_bad.yaml
cells:
  - {id: h01, type: hub, at: [0, 0, 0]}
