# yaml-language-server: $schema=../springnet/schema.json
# A 100 kg machine running at 1500 rpm on four mounts that sag 25 mm under it:
# what share of its 250 N out-of-balance force reaches the floor?
name: machine-on-mounts
mass: 100                      # kg
springs:                       # four mounts, 9807 N/m each: 25 mm of static deflection
  - [mass, ground, 9806.65]
  - [mass, ground, 9806.65]
  - [mass, ground, 9806.65]
  - [mass, ground, 9806.65]
dampers: [[mass, ground, 198.06]]  # N·s/m: ζ = c/2√(km) = 0.05
excitation:
  force: {amplitude: 250 N}        # at the mass
  frequency: 1500 rpm
