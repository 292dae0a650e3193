# cara scenario strategy: three dynamic obstacles starting in the 20 cm border outside the table.
version: 1
name: dynamic3
description: Three moving box obstacles (at most 0.6 m/s), replaced when they leave; no person.
obstacles:
  count: {min: 3, max: 3}
  dynamic_share: 1.0
