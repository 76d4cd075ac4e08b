# yaml-language-server: $schema=../springnet/schema.json
# Inputs written the way textbooks write them: weights, radii of gyration about the centre
# of mass, and speeds in rpm or Hz (a cycle is 2π rad: springnet converts through 2π).
name: machine-on-mounts
weight: "450 lbf"                 # m = W/g, with standard gravity: 204.1 kg
gravity: "9.80665 m/s^2"          # standard: and so the static deflection δ = W/k
springs:
  - {name: mount-left, between: [ground, mass], k: "1200 lbf/in"}
  - {name: mount-right, between: [ground, mass], k: "1200 lbf/in"}
---
# A connecting rod swinging on a knife edge: k_G about its centre of mass, as handbooks
# give it; J about the pivot follows from the parallel-axis theorem, J = m·(k_G² + r²).
name: connecting-rod
kind: compound
weight: "2.2 lbf"
pivot_to_cm: "6 in"
radius_of_gyration_cm: "2.5 in"
initial: {x0: "10 deg", v0: 0}
---
# A flywheel on a shaft, set turning at 1 Hz (2π rad/s) from rest at its equilibrium.
name: flywheel
kind: torsional
inertia: {disc: {mass: 12, radius: "150 mm"}}
springs:
  - {name: shaft, between: [ground, mass], shaft: {G: "80 GPa", d: "20 mm", length: "600 mm"}}
initial: {x0: 0, v0: "1 Hz"}
