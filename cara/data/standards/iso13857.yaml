# ISO 13857:2019 safety distances. Source: standards.md §7.
id: ISO 13857
title: Safety of machinery - Safety distances to prevent hazard zones being reached
edition: "2019"
upward_reach_mm:
  low_risk: {value: 2500, mark: V}
  high_risk: {value: 2700, mark: V}
min_structure_height_mm: {value: 1000, mark: V}
high_risk_min_structure_height_mm: {value: 1400, mark: V}
# Conservative reach-over model used by cara.access (no 2-D table shipped): a person reaches
# 850 mm (upper limb) beyond the edge of any structure.
reach_over_mm: {value: 850, mark: C}
# Table 4, persons >= 14 years: rows (max opening e in mm, inclusive) -> s_r (mm).
table4:
  mark: V
  rows:
    - {max_e: 4, slot: 2, square: 2, round: 2}
    - {max_e: 6, slot: 10, square: 5, round: 5}
    - {max_e: 8, slot: 20, square: 15, round: 5}
    - {max_e: 10, slot: 80, square: 25, round: 20}
    - {max_e: 12, slot: 100, square: 80, round: 80}
    - {max_e: 20, slot: 120, square: 120, round: 120}
    - {max_e: 30, slot: 850, square: 120, round: 120}
    - {max_e: 40, slot: 850, square: 200, round: 120}
    - {max_e: 120, slot: 850, square: 850, round: 850}
  short_slot: {max_e_min: 20, max_e: 30, max_length: 65, value: 200}
