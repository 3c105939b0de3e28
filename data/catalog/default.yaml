# The default catalog of cell types (DESIGN §2), after Zhang et al., IEEE Access 7 (2019).
# It must stay equal to cellsat::Catalog::default_catalog(); a test checks it
# (IoInputs.DefaultCatalogFileEqualsBuiltIn). `functional` lists the local faces that
# carry no standard interface; basic types have none.
format: cellsat-catalog
version: 1
types:
  controller:    {class: basic}
  computation:   {class: basic}
  navigation:    {class: basic}
  power:         {class: basic}
  thruster:      {class: specialized, functional: [+z]}
  communication: {class: specialized, functional: [+z]}
  solar_panel:   {class: specialized, functional: [+x, -x]}
