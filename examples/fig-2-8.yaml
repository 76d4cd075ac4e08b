# yaml-language-server: $schema=../springnet/schema.json
# A network of springs above and below the mass (a classic textbook exercise):
# k1 and k2 in series, that pair in parallel with k3 above the mass; k4 and k5 below it.
name: fig-2-8
mass: 2.0                 # kg; the inertia sits at node "mass"
ground: [ceiling, floor]  # fixed supports; all of them are one fixed node. Default: [ground]
springs:
  - {name: k1, between: [ceiling, n1], k: 1000}    # N/m
  - {name: k2, between: [n1, mass], k: 1000}
  - {name: k3, between: [ceiling, mass], k: 500}
  - {name: k4, between: [mass, floor], k: 300}
  - [mass, floor, 300]                             # compact form [end, end, k]; named k5 by position
