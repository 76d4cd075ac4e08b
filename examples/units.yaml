# yaml-language-server: $schema=../springnet/schema.json
# A machine foot on two mounts, written in the units on the drawing: springnet converts
# each quantity to SI and checks its dimension (a stiffness in kg is an error).
name: foot-on-mounts
mass: "500 g"
gravity: "32.174 ft/s^2"
springs:
  - {name: rubber, between: [ground, mass], k: "2 kN/m"}
  - {name: coil, between: [mass, ground], k: "25 lbf/in"}
dampers: [[ground, mass, "12 N*s/m"]]
initial: {x0: "10 mm", v0: "0.5 m/s"}
