# yaml-language-server: $schema=../springnet/schema.json
# A two-storey shear frame: each floor a mass, each storey's columns a spring.
# Two masses, so two modes: the floors sway together (the first), then against each other.
name: two-storey
masses: {floor1: 2000, floor2: "1.5 t"}     # node → mass (kg, or with a unit)
springs:
  - [ground, floor1, 4.0e6]                 # the first storey's columns (N/m)
  - [floor1, floor2, 2.0e6]                 # the second storey's
dampers: [[ground, floor1, 8000]]           # N·s/m: not proportional, so complex modes
initial: {floor2: {x0: 0.01}}               # the top floor pulled 1 cm and let go
