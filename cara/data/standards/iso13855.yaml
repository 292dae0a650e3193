# ISO 13855 minimum (2010) / separation (2024) distances. Source: standards.md §5.
id: ISO 13855
title: Safety of machinery - Positioning of safeguards with respect to the approach of the human body
editions:
  "2010":
    K_walk_mm_s: {value: 1600, mark: V}
    K_hand_mm_s: {value: 2000, mark: V}
    perpendicular:
      max_d_fine_mm: {value: 40, mark: V}        # S = 2000 T + 8 (d - 14), d <= 40
      c_per_mm: {value: 8, mark: V}
      d_offset_mm: {value: 14, mark: V}
      min_S_mm: {value: 100, mark: V}
      recalc_threshold_mm: {value: 500, mark: V}  # S > 500: may recalc with K = 1600, >= 500
      max_d_coarse_mm: {value: 70, mark: V}       # 40 < d <= 70: S = 1600 T + 850
      c_coarse_mm: {value: 850, mark: V}
    parallel:
      c_base_mm: {value: 1200, mark: V}           # C = 1200 - 0.4 H
      c_per_H: {value: 0.4, mark: V}
      c_min_mm: {value: 850, mark: V}
      H_max_mm: {value: 1000, mark: V}
      H_min_per_d: {value: 15, mark: V}           # H >= 15 (d - 50)
      H_min_d_offset_mm: {value: 50, mark: V}
  "2024":
    K_walk_mm_s: {value: 1600, mark: V}
    K_hand_mm_s: {value: 2000, mark: V}
    perpendicular:
      # 2024 introduces d_e and a new 40-55 mm formula that is not reproduced here: cara
      # applies the 2010 constants with d_e = d and flags them unverified for this edition.
      max_d_fine_mm: {value: 40, mark: M}
      c_per_mm: {value: 8, mark: M}
      d_offset_mm: {value: 14, mark: M}
      min_S_mm: {value: 100, mark: M}
      recalc_threshold_mm: {value: 500, mark: M}
      max_d_coarse_mm: {value: 70, mark: M}
      c_coarse_mm: {value: 850, mark: M}
    parallel:
      D_DS_mm: {value: 1200, mark: V}             # C = 1200 - 0.4 H discontinued
      H_max_mm: {value: 1000, mark: M}
      H_min_per_d: {value: 15, mark: M}
      H_min_d_offset_mm: {value: 50, mark: M}
# Scanner supplements (manufacturer data, not the standard).
supplements:
  reflector_mm: {value: 350, mark: V, source: "SICK microScan3: retroreflector within 6 m"}
  scanner_tolerance_mm: {value: 100, mark: V, source: "Datalogic C_TOLERANCE"}
# Table 1 (2010): additional distance C_RO for reaching over a vertical ESPE.
# rows: a = hazard height (mm), columns: b = height of the upper edge of the detection zone.
c_ro:
  mark: V
  b: [900, 1000, 1100, 1200, 1300, 1400, 1600, 1800, 2000, 2200, 2400, 2600]
  rows:
    2600: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    2500: [400, 400, 350, 300, 300, 300, 300, 300, 250, 150, 100, 0]
    2400: [550, 550, 550, 500, 450, 450, 400, 400, 300, 250, 100, 0]
    2200: [800, 750, 750, 700, 650, 650, 600, 550, 400, 250, 0, 0]
    2000: [950, 950, 850, 850, 800, 750, 700, 550, 400, 0, 0, 0]
    1800: [1100, 1100, 950, 950, 850, 800, 750, 550, 0, 0, 0, 0]
    1600: [1150, 1150, 1100, 1000, 900, 850, 750, 450, 0, 0, 0, 0]
    1400: [1200, 1200, 1100, 1000, 900, 850, 650, 0, 0, 0, 0, 0]
    1200: [1200, 1200, 1100, 1000, 850, 800, 0, 0, 0, 0, 0, 0]
    1000: [1200, 1150, 1050, 950, 750, 700, 0, 0, 0, 0, 0, 0]
    800: [1150, 1050, 950, 800, 500, 450, 0, 0, 0, 0, 0, 0]
    600: [1050, 950, 750, 550, 0, 0, 0, 0, 0, 0, 0, 0]
    400: [900, 700, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    200: [600, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    0: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
  unverified_cells: [[1200, 1300]]   # text extraction showed "85", read as 850 [M]
