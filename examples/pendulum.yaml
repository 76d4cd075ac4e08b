# yaml-language-server: $schema=../springnet/schema.json
# A simple pendulum: ω = √(g/l) for small swings. Released from 60°, it swings with a
# longer period than the small-angle one: springnet gives the exact period too.
name: one-metre-pendulum
kind: pendulum
length: 1.0            # m
gravity: 9.80665       # m/s² (the default)
initial: {x0: 1.0471975511965976, v0: 0}   # 60° in rad, at rest
---
# A compound (physical) pendulum: a uniform 1 m rod of 3 kg pivoted at one end.
# J about its centre is m·L²/12; about the pivot, by the parallel-axis theorem, m·L²/3.
name: rod-pivoted-at-its-end
kind: compound
mass: 3.0              # kg
pivot_to_cm: 0.5       # m, from the pivot to the centre of mass
inertia_cm: 0.25       # kg·m² = 3 · 1² / 12
initial: {x0: 0.1, v0: 0}
