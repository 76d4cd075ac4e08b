# yaml-language-server: $schema=../springnet/schema.json
# The isolator as a catalogue gives it: mounts that sag 25 mm under the machine, with 5%
# of critical damping. k = m·g/δ and c = 2ζ√(k·m) are derived; f_n = √(g/δ)/2π = 3.15 Hz,
# and at 1500 rpm the mounts pass T = 2.06% of the 250 N out-of-balance force (97.9% isolation).
name: isolator-deflection
mass: 100                      # kg
static_deflection: 25 mm       # in place of springs: k = m·g/δ (g = 9.80665 m/s² unless 'gravity:')
damping: {ratio: 0.05}         # in place of dampers: c = 2ζ√(k·m); or {log_decrement: 0.3}, {amplitude_ratio: 0.5, cycles: 3}
initial: {x0: 5 mm}            # a push: ωA, ω²A and ½kA² of the free motion
excitation:
  force: {amplitude: 250 N}    # at the mass
  frequency: 1500 rpm
