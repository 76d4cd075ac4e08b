# yaml-language-server: $schema=../springnet/schema.json
# Springs given as parts: a 250 g mass hangs on a coil spring from the tip of a steel
# cantilever, and a nylon cord at 30° to the vertical steadies it (k·cos²θ along the motion).
name: coil-and-beam
mass: 250 g
springs:
  - name: arm # k = 3·E·I/L³ at the tip, I = b·h³/12 (h along the motion)
    between: [ground, tip]
    beam: {E: 200 GPa, section: {rectangle: {b: 20 mm, h: 3 mm}}, length: 150 mm, support: cantilever}
  - name: hanger # k = G·d⁴/(8·D³·n)
    between: [tip, mass]
    coil: {G: 79.3 GPa, d: 2 mm, D: 16 mm, n: 6}
  - name: stay # k = E·A/L along the cord
    between: [mass, ground]
    bar: {E: 3 GPa, A: 1 mm^2, length: 1 m}
    angle: 30 deg
