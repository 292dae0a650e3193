# cara scenario strategy: a person in every scenario; half of them show erroneous motion at a
# hazard zone (reaching into it, leaning over the table, a sudden approach at 1.6 m/s).
version: 1
name: human
description: Up to three obstacles and a person moving in the access areas.
obstacles:
  count: {min: 0, max: 3}
  dynamic_share: 0.5
human:
  share: 1.0
  near_hazard_share: 0.5
  kinds: {reach_into_zone: 1, lean_over_table: 1, sudden_approach: 1}
  # stature: {min: 1.53, max: 1.88}   # default: the layout's population (P5F-P95M + shoes)
  walking_speed: {min: 0.5, max: 1.4}
  approach_speed: 1.6
  lean_deg: 60
  waypoints: 4
  horizon: 10.0
  dt: 0.1
