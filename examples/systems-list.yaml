# yaml-language-server: $schema=../springnet/schema.json
# Several systems in one document: a top-level 'systems:' list.
# Springs that carry no load (a dead end, a detached pair) are reported as unused.
systems:
  - name: with-dead-end
    mass: 1.0
    springs:
      - {name: main, between: [mass, ground], k: 400}
      - {name: dangling, between: [mass, tip], k: 50}
  - name: with-detached-pair
    mass: 4.0
    springs:
      - {name: main, between: [mass, ground], k: 400}
      - {name: left, between: [a, b], k: 10}
      - {name: right, between: [a, b], k: 10}
