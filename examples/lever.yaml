# yaml-language-server: $schema=../springnet/schema.json
# A bell crank: a bar pivoted at O, a spring at each side of the pivot, the mass at its end.
# Each node on the bar moves d·θ (d its signed distance from O), so referred to the mass
# (x = 0.9·θ) a spring k at arm d counts k·(d/0.9)², and the bar's own inertia J counts J/0.9².
name: bell-crank
mass: 2.0                      # kg, at node "mass" on the bar
ground: [ground, O]            # the pivot is a support
springs:
  - {name: kA, between: [A, ground], k: 9000}        # 9000·(0.3/0.9)² = 1000 N/m at the mass
  - {name: kB, between: [ground, B], k: "4 kN/m"}    # 4000·(0.2/0.9)² = 197.5 N/m
dampers: [[A, ground, 36]]                           # 36·(0.3/0.9)² = 4 N·s/m at the mass
levers:
  - {name: bar, pivot: O, arms: {A: 0.3, B: "-200 mm", mass: 0.9}, inertia: "0.5 kg*m^2"}
initial: {x0: "10 mm"}
---
# A mass on a spring that is not light: 300 g of coil under 2 kg. Rayleigh's method adds
# a third of it at the mass; a note gives the exact answer (the spring as a uniform bar).
name: heavy-spring
mass: 2.0
springs:
  - {name: coil, between: [mass, ground], k: 1000, mass: "300 g"}
---
# Two masses on one lever are one coordinate, its rotation θ: with the block on the
# spring at B, two modes. The shapes are each node's displacement (d·θ on the bar).
name: lever-and-block
masses: {A: 1.0, block: 2.0}
ground: [ground, O]
springs:
  - [A, ground, 1000]
  - [B, block, 500]
  - [block, ground, 300]
levers:
  - {name: bar, pivot: O, arms: {A: 0.3, B: -0.6}, inertia: 0.1}
