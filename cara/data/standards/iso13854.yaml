# ISO 13854:2017 minimum gaps to avoid crushing. Source: standards.md §6 [V2].
id: ISO 13854
title: Safety of machinery - Minimum gaps to avoid crushing of parts of the human body
edition: "2017"
gaps_mm:
  body: {value: 500, mark: V2}
  head: {value: 300, mark: V2}
  leg: {value: 180, mark: V2}
  foot: {value: 120, mark: V2}
  toes: {value: 50, mark: V2}
  arm: {value: 120, mark: V2}
  hand_wrist_fist: {value: 100, mark: V2}
  finger: {value: 25, mark: V2}
# Which ISO 13854 body part a body region (cara.body) can bring into a gap (cara's mapping).
region_parts:
  skull_forehead: [head]
  face: [head]
  neck: [head]
  back_shoulders: [body]
  chest: [body]
  abdomen: [body]
  pelvis: [body]
  upper_arms_elbows: [arm]
  lower_arms_wrists: [arm, hand_wrist_fist]
  hands_fingers: [hand_wrist_fist, finger]
  thighs_knees: [leg]
  lower_legs: [leg, foot, toes]
