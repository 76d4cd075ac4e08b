# yaml-language-server: $schema=../springnet/schema.json
# A 100 kg machine on four mounts, as built: each mount's stiffness spreads by 10% (a bare
# percentage is a normal spread, its standard deviation that share of the value written),
# the mass is an estimate between 95 and 105 kg, the damping ±20% (lognormal: never < 0).
# What share of units falls below 12 Hz?  springnet study examples/tolerances.yaml --limit "frequency>=12 Hz"
name: mounted-machine
mass: 100 kg
springs:
  - {name: front-left, between: [ground, mass], k: 150 kN/m}
  - {name: front-right, between: [ground, mass], k: 150 kN/m}
  - {name: rear-left, between: [ground, mass], k: 150 kN/m}
  - {name: rear-right, between: [ground, mass], k: 150 kN/m}
dampers: [[ground, mass, 600]]            # N·s/m: ζ = 0.039
tolerances:
  front-left: 10%
  front-right: 10%
  rear-left: 10%
  rear-right: 10%
  mass: uniform(95 kg, 105 kg)
  c1: lognormal(600, 20%)
