# yaml-language-server: $schema=../springnet/schema.json
# A pendulum with a horizontal spring at its bob: V = m·g·l·(1 − cos θ) + ½·k·(l·sin θ)².
# Linearised about θ = 0: m·l²·θ̈ + (m·g·l + k·l²)·θ = 0, so ω² = g/l + k/m. The
# coordinate is an angle (rad) by its name; g is standard gravity, as a note says.
name: pendulum-with-spring
kind: energy
coordinate: theta
parameters: {m: "0.5 kg", l: "40 cm", k: "20 N/m"}
kinetic: "1/2*m*l**2*thetadot**2"
potential: "m*g*l*(1 - cos(theta)) + 1/2*k*(l*sin(theta))**2"
initial: {x0: "5 deg"}
---
# A mass hanging on a spring, gravity in its potential: the equilibrium is where
# ∂V/∂x = 0, x₀ = m·g/k below the spring's free length (x measured downwards).
name: hanging-mass
kind: energy
coordinate: x
parameters: {m: "2 kg", k: "1 kN/m", g: "9.81 m/s^2"}
kinetic: "1/2*m*xdot**2"
potential: "1/2*k*x**2 - m*g*x"
---
# Balanced upside down: an unstable equilibrium, reported as such (with the rate at
# which a small disturbance grows, e^(λt), λ = √(g/l)).
name: inverted-pendulum
kind: energy
coordinate: theta
parameters: {m: "1 kg", l: "1 m"}
kinetic: "1/2*m*l**2*thetadot**2"
potential: "m*g*l*cos(theta)"
