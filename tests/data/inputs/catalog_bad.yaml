format: cellsat-catalog
version: 1
types:
  hub: {class: basic}
  dish: {class: special, functional: [+z]}
