# yaml-language-server: $schema=../springnet/schema.json
# A torsional pendulum: a steel disc on a shaft clamped at its top (Table 2.2: ω = √(κ/J)).
# The shaft's stiffness is κ = G·Jp/l with Jp = π·d⁴/32; the disc's inertia is J = m·r²/2.
name: disc-on-shaft
kind: torsional
inertia: {disc: {mass: 2.0, radius: 0.1}}       # kg, m → J = 0.01 kg·m²
springs:
  - {name: shaft, between: [ground, mass], shaft: {G: 80.0e9, d: 0.01, length: 0.5}}
initial: {x0: 0.05, v0: 0}                      # rad, rad/s: twisted and let go
---
# Two shafts, one above and one below the rotor, clamped at both ends: they act in
# parallel on it, like the springs above and below a mass. One is hollow.
name: rotor-between-clamps
kind: torsional
inertia: {value: 0.04, at: rotor}
ground: [top-clamp, bottom-clamp]
springs:
  - {name: upper, between: [top-clamp, rotor], shaft: {G: 80.0e9, d: 0.012, length: 0.4}}
  - {name: lower, between: [rotor, bottom-clamp], shaft: {G: 80.0e9, d: 0.016, d_inner: 0.010, length: 0.6}}
dampers:
  - {name: oil-film, between: [rotor, top-clamp], c: 0.5}   # N·m·s/rad
