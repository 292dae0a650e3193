# cara scenario strategy (format version 1); units: metres, seconds, m/s, degrees.
# See docs/scenarios.md for every key. This file spells out cara's defaults.
version: 1
name: default
description: 0 to 3 box obstacles, each static or dynamic with equal odds; no person.
goal:
  clearance: 0.03            # m, no obstacle comes closer to the goal point
obstacles:
  count: {min: 0, max: 3}    # obstacles per scenario, uniform
  dynamic_share: 0.5         # probability that an obstacle moves
  half_size: {min: [0.02, 0.02, 0.02], max: [0.05, 0.05, 0.05]}   # m, per axis, uniform
  bands:                     # static obstacles: distance of the centre to the goal (m)
    near: {min: 0.0, max: 0.10, share: 0.4}
    mid: {min: 0.10, max: 0.25, share: 0.4}
    far: {min: 0.25, share: 0.2}          # no max: anywhere in the static region
  dynamics:
    max_speed: 0.6           # m/s, never exceeded
    min_speed: 0.1           # m/s
    change_rate: 0.5         # direction changes per second (Poisson)
    toward_probability: 0.5  # a new direction points towards the goal (else away)
    direction_jitter_deg: 20
workspace:
  border: 0.20               # m, band outside the table where dynamic obstacles start
  height: 0.50               # m, obstacle ceiling above the table top (at least the task top)
human:
  share: 0.0                 # probability that a person is present
validation:
  spacing: 0.05              # m, goal grid pitch
  repeats: 10                # per goal, when obstacles can be dynamic
