# ISO/TS 15066:2016 Annex A body model (absorbed by ISO 10218-2:2025; numbers unchanged is
# not verified). Source: standards.md §4. Table A.2 and A.3 are [V2].
id: ISO/TS 15066
title: Robots and robotic devices - Collaborative robots, Annex A
edition: "2016"
transient_factor: {value: 2, mark: V2}     # Table A.2 footnote c: transient = 2 x quasi-static
# Table A.2 quasi-static limits per region: force_N for the region, pressure_N_cm2 per area.
# transient: false = contact not permissible (no transient limit).
regions:
  skull_forehead:
    force_N: 130
    transient: false
    areas: {"1 middle of forehead": 130, "2 temple": 110}
  face:
    force_N: 65
    transient: false
    areas: {"3 masticatory muscle": 110}
  neck:
    force_N: 150
    transient: true
    areas: {"4 neck muscle": 140, "5 seventh neck muscle": 210}
  back_shoulders:
    force_N: 210
    transient: true
    areas: {"6 shoulder joint": 160, "7 fifth lumbar vertebra": 210}
  chest:
    force_N: 140
    transient: true
    areas: {"8 sternum": 120, "9 pectoral muscle": 170}
  abdomen:
    force_N: 110
    transient: true
    areas: {"10 abdominal muscle": 140}
  pelvis:
    force_N: 180
    transient: true
    areas: {"11 pelvic bone": 210}
  upper_arms_elbows:
    force_N: 150
    transient: true
    areas: {"12 deltoid muscle": 190, "13 humerus": 220}
  lower_arms_wrists:
    force_N: 160
    transient: true
    areas: {"14 radial bone": 190, "15 forearm muscle": 180, "16 arm nerve": 180}
  hands_fingers:
    force_N: 140
    transient: true
    areas:
      "17 forefinger pad D": 300
      "18 forefinger pad ND": 270
      "19 forefinger end joint D": 280
      "20 forefinger end joint ND": 220
      "21 thenar eminence": 200
      "22 palm D": 260
      "23 palm ND": 260
      "24 back of hand D": 200
      "25 back of hand ND": 190
  thighs_knees:
    force_N: 220
    transient: true
    areas: {"26 thigh muscle": 250, "27 kneecap": 220}
  lower_legs:
    force_N: 130
    transient: true
    areas: {"28 middle of shin": 220, "29 calf muscle": 210}
mark_a2: V2
# Table A.3: effective spring constant K (N/mm) and effective mass m_H (kg).
table_a3:
  mark: V2
  rows:
    skull_forehead: {k_N_mm: 150, m_H_kg: 4.4}
    face: {k_N_mm: 75, m_H_kg: 4.4}
    neck: {k_N_mm: 50, m_H_kg: 1.2}
    back_shoulders: {k_N_mm: 35, m_H_kg: 40}
    chest: {k_N_mm: 25, m_H_kg: 40}
    abdomen: {k_N_mm: 10, m_H_kg: 40}
    pelvis: {k_N_mm: 25, m_H_kg: 40}
    upper_arms_elbows: {k_N_mm: 30, m_H_kg: 3}
    lower_arms_wrists: {k_N_mm: 40, m_H_kg: 2}
    hands_fingers: {k_N_mm: 75, m_H_kg: 0.6}
    thighs_knees: {k_N_mm: 50, m_H_kg: 75}
    lower_legs: {k_N_mm: 60, m_H_kg: 75}
# SSM (5.5.4): human approach speed when not monitored.
ssm_human_speed_m_s: {value: 1.6, mark: M}
