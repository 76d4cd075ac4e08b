# yaml-language-server: $schema=../springnet/schema.json
# A rigid frame: the two mounting points of a motor are one body (k: rigid),
# each sitting on its own isolator, with a stay spring from the mass.
name: motor-on-frame
mass: {value: 40, at: motor}
ground: [floor, wall]
springs:
  - {name: shaft-mount, between: [motor, frame-left], k: 8.0e5}
  - {name: frame, between: [frame-left, frame-right], k: rigid}
  - {name: iso-left, between: [frame-left, floor], k: 2.0e5}
  - {name: iso-right, between: [frame-right, floor], k: 2.0e5}
  - {name: stay, between: [motor, wall], k: 5.0e4}
