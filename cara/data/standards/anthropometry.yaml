# Anthropometric data used by cara.access and cara.hazards.
# Lengths in metres. `verified` mirrors the marks of shared/reference/standards.md:
# [V]/[V2] -> true (read in a cited public source), [M] or [C]-from-[M] -> false.
schema: cara.anthropometry/1
version: 1

statures:
  source: "Pheasant, British adults aged 19-65 (CityU online anthropometry); US 19-65 alongside"
  verified: true
  british:
    male: {p5: 1.625, p50: 1.740, p95: 1.855}
    female: {p5: 1.505, p50: 1.610, p95: 1.710}
  us:
    male: {p5: 1.640, p50: 1.755, p95: 1.870}
    female: {p5: 1.520, p50: 1.625, p95: 1.730}

allowances:
  source: "Pheasant (CityU online anthropometry): shoes ~25 mm, safety helmet 35 mm"
  verified: true
  shoes: 0.025
  helmet: 0.035

# Default population: P5 female to P95 male, British, with shoes.
default_population:
  persons:
    - {id: british_female_p5, table: british, sex: female, percentile: p5}
    - {id: british_male_p95, table: british, sex: male, percentile: p95}
  shoes: true
  helmet: false

landmarks:
  # Heights as fractions of stature (Drillis & Contini 1966, in Winter's Biomechanics).
  source: "Drillis & Contini 1966, as reproduced in Winter, Biomechanics and Motor Control of Human Movement"
  verified: false
  fractions:
    vertex: 1.0
    eye: 0.936
    chin: 0.870
    shoulder: 0.818
    chest: 0.720
    elbow: 0.630
    hip: 0.530
    wrist: 0.485
    fingertip: 0.377
    knee: 0.285
    ankle: 0.039
    floor: 0.0

# Height band of each ISO/TS 15066 region for a standing person: from the `low` landmark of
# the shortest person (barefoot) to the `high` landmark of the tallest (plus shoes), widened by
# `margin` each side. Reproduces standards.md section 8 (values in `reference_mm`).
height_bands:
  source: "standards.md section 8, computed from the landmark fractions"
  verified: false
  regions:
    skull_forehead: {low: chin, high: vertex, reference_mm: [1310, 1855]}
    face: {low: chin, high: vertex, reference_mm: [1310, 1855]}
    neck: {low: shoulder, high: chin, reference_mm: [1230, 1615]}
    back_shoulders: {low: chest, high: shoulder, reference_mm: [1080, 1520]}
    chest: {low: chest, high: shoulder, reference_mm: [1080, 1520]}
    abdomen: {low: hip, high: chest, reference_mm: [800, 1340]}
    pelvis: {low: hip, high: hip, margin: 0.100, reference_mm: [700, 1080]}
    upper_arms_elbows: {low: elbow, high: shoulder, reference_mm: [950, 1520]}
    lower_arms_wrists: {low: wrist, high: elbow, reference_mm: [730, 1170]}
    hands_fingers: {low: fingertip, high: wrist, reference_mm: [570, 900]}
    thighs_knees: {low: knee, high: hip, reference_mm: [430, 985]}
    # ISO/TS 15066 has no foot region: the feet (0 to ~100 mm) are counted with the lower legs.
    lower_legs: {low: floor, high: knee, reference_mm: [0, 530]}

reach:
  upper_limb_from_shoulder:
    value: 0.850
    source: "ISO 13857:2019 Table 4: openings over 40 mm admit the arm to the shoulder, s_r >= 850 mm"
    verified: true
  upper_arm_length:
    value: 0.400
    source: "cara default: shoulder-elbow length, about P95 male (Pheasant) rounded up"
    verified: false
  torso_lean:
    value: 0.500
    source: "cara default: how far the head and shoulders come past the edge of a table when bending over it"
    verified: false
  body_overhang:
    value: 0.200
    source: "cara default: how far the body of a person standing at the edge of an area protrudes past it (torso, knees, toes)"
    verified: false
  lower_limb_through_gap:
    value: 1.100
    source: "ISO 13857:2019 lower limbs (standards.md section 7, zt-grassberger.at): a leg through a slot up to 180 mm, safety distance >= 1100 mm; used for every gap under a fence up to 180 mm"
    verified: false
  bend_clearance:
    value: 0.300
    source: "standards.md section 8 rule 3: head and neck down to table height + 0.3-0.5 m (lower end used)"
    verified: false

# ISO 13854 gaps (and cara's region mapping), ISO 13857 Table 4 and the upward reach are read
# from iso13854.yaml / iso13857.yaml (cara.risk.tables), not repeated here.
