# yaml-language-server: $schema=../springnet/schema.json
# A 1 kg mass on a 400 N/m spring (ω₀ = 20 rad/s), hung under gravity, with three dampers:
# c = 8 (ζ = 0.2, underdamped), c = 40 (ζ = 1, critically damped) and c = 100 (overdamped).
# Pulled down 10 mm and let go.
name: underdamped
mass: 1.0
gravity: 9.80665
springs: [[ceiling, mass, 400]]
ground: ceiling
dampers: [[ceiling, mass, 8]]          # N·s/m
initial: {x0: 0.01, v0: 0}
---
name: critically-damped
mass: 1.0
springs: [[ground, mass, 400]]
dampers:
  - {name: dashpot, between: [ground, mass], c: 40}
initial: {x0: 0.01, v0: 0}
---
name: overdamped
mass: 1.0
springs: [[ground, mass, 400]]
dampers:                               # two dashpots side by side: c adds up
  - [ground, mass, 60]
  - [ground, mass, 40]
initial: {x0: 0.01, v0: 0}
