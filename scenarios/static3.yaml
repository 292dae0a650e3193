# cara scenario strategy: three static obstacles (20 % far, 40 % mid, 40 % near the goal).
version: 1
name: static3
description: Three static box obstacles placed by distance band around the goal; no person.
obstacles:
  count: {min: 3, max: 3}
  dynamic_share: 0.0
