# yaml-language-server: $schema=../springnet/schema.json
# A 120 kg compressor on four rubber mounts, each mount two pads stacked in series.
# Stacking halves a mount's stiffness; four mounts side by side add up.
name: compressor-on-mounts
mass: {value: 120, at: frame}
ground: floor
springs:
  - {name: pad-fl-top, between: [frame, fl], k: 4.0e5}
  - {name: pad-fl-bot, between: [fl, floor], k: 4.0e5}
  - {name: pad-fr-top, between: [frame, fr], k: 4.0e5}
  - {name: pad-fr-bot, between: [fr, floor], k: 4.0e5}
  - {name: pad-rl-top, between: [frame, rl], k: 4.0e5}
  - {name: pad-rl-bot, between: [rl, floor], k: 4.0e5}
  - {name: pad-rr-top, between: [frame, rr], k: 4.0e5}
  - {name: pad-rr-bot, between: [rr, floor], k: 4.0e5}
