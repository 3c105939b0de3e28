# A small custom catalog: a basic hub and a dish whose +z face carries an antenna mesh.
format: cellsat-catalog
version: 1
types:
  hub: {class: basic}
  dish:
    class: specialized
    functional: [+z]
    mesh: meshes/dish.stl
