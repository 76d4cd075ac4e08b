# yaml-language-server: $schema=../springnet/schema.json
# A bridge: no spring is in series or in parallel with another, so the rules alone
# cannot reduce it; springnet solves it by nodal analysis.
#        top
#      /  |  \
#  mass   k3  ground
#      \  |  /
#       bottom
name: bridge
mass: 1.5
force: 10            # N, the static force for --loads
springs:
  - {name: k1, between: [mass, top], k: 2000}
  - {name: k2, between: [mass, bottom], k: 3000}
  - {name: k3, between: [top, bottom], k: 1000}
  - {name: k4, between: [top, ground], k: 4000}
  - {name: k5, between: [bottom, ground], k: 1500}
