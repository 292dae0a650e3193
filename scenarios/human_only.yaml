# cara scenario strategy: a person in every scenario and no boxes -- the seed paper's final
# experiment (UR5 with a person moving at random). Half of the persons show erroneous motion at
# a hazard zone (reaching into it, leaning over the table, a sudden approach at 1.6 m/s); the
# others walk at random through the access areas. Same person model as `human`.
version: 1
name: human_only
description: A person moving in the access areas, no box obstacles.
obstacles:
  count: {min: 0, max: 0}
  dynamic_share: 0.0
human:
  share: 1.0
  near_hazard_share: 0.5
  kinds: {reach_into_zone: 1, lean_over_table: 1, sudden_approach: 1}
  walking_speed: {min: 0.5, max: 1.4}
  approach_speed: 1.6
  lean_deg: 60
  waypoints: 4
  horizon: 10.0
  dt: 0.1
