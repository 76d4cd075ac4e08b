# yaml-language-server: $schema=../springnet/schema.json
# The energy method (section 2.6): a disc of mass m and radius r rolls without slipping,
# its centre held by a spring k. It moves and turns: T = ½·m·ẋ² + ½·J·(ẋ/r)² with
# J = ½·m·r², and V = ½·k·x². The equivalent inertia ∂²T/∂ẋ² = 3m/2, so ω = √(2k/3m).
name: rolling-disc
kind: energy
coordinate: x                          # a length (m); its rate is written xdot
parameters: {m: "2 kg", k: "1 kN/m", r: "10 cm"}
kinetic: "1/2*m*xdot**2 + 1/2*(1/2*m*r**2)*(xdot/r)**2"
potential: "1/2*k*x**2"
---
# The same disc with a damper at its centre: Rayleigh's dissipation function D = ½·c·ẋ²,
# and set moving at 0.5 m/s from its equilibrium.
name: rolling-disc-damped
kind: energy
coordinate: x
parameters: {m: "2 kg", k: "1 kN/m", r: "10 cm", c: "12 N*s/m"}
kinetic: "1/2*m*xdot**2 + 1/2*(1/2*m*r**2)*(xdot/r)**2"
potential: "1/2*k*x**2"
dissipation: "1/2*c*xdot**2"
initial: {v0: "0.5 m/s"}
