# yaml-language-server: $schema=../springnet/schema.json
# Several systems in one file: one YAML document each, separated by '---'.
name: single-spring
mass: 0.5
springs:
  - [mass, ground, 200]
---
name: two-in-series
mass: 0.5
springs:
  - [ground, middle, 200]
  - [middle, mass, 200]
---
name: two-in-parallel
mass: 0.5
springs:
  - [ground, mass, 200]
  - [ground, mass, 200]
