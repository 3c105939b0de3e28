# The default catalog of cell types (DESIGN §2), after Zhang et al., IEEE Access 7 (2019).
# It must stay equal to cellsat::Catalog::default_catalog(); a test checks it
# (IoInputs.DefaultCatalogFileEqualsBuiltIn). `functional` lists the local faces that
# carry no standard interface; basic types have none. `mesh` names the functional parts'
# geometry (paths relative to this file); the built-in catalog generates the same
# triangles in code (src/catalog/meshes.cpp).
format: cellsat-catalog
version: 1
types:
  controller:    {class: basic}
  computation:   {class: basic}
  navigation:    {class: basic}
  power:         {class: basic}
  thruster:      {class: specialized, functional: [+z], mesh: ../meshes/thruster.stl}
  communication: {class: specialized, functional: [+z], mesh: ../meshes/antenna.stl}
  solar_panel:   {class: specialized, functional: [+x, -x], mesh: ../meshes/solar_panel.stl}
