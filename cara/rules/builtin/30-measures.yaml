# Which safety measures to recommend (ISO 12100:2010 6.1 three-step method).
cara_rules: 1
rules:
  - id: M-SSM-FREQUENT
    when: "per_hour > 4 or exposure_fraction > 0.05"
    standard: ISO/TS 15066:2016
    clause: "5.5.4 (speed and separation monitoring)"
    text: "Frequent access ($per_hour /h): speed and separation monitoring with a safety-rated laser scanner"
    recommend: [ssm]
    phase: before
  - id: M-GUARD-RARE
    when: "per_hour <= 1 and exposure_fraction <= 0.05"
    standard: ISO 13857:2019
    clause: "4.2, Table 4 (reaching over and through)"
    text: "Rare access ($per_hour /h): fixed or interlocked guards at ISO 13857 safety distances"
    recommend: [guard]
    phase: before
  - id: M-PFL-IMPACT
    when: "zone_type == 'impact' and not head_face_exposed"
    standard: ISO/TS 15066:2016
    clause: "5.5.5 (power and force limiting), Annex A.3"
    text: "Power and force limiting with the ISO/TS 15066 speed limits per body region"
    recommend: [pfl]
    phase: before
  - id: M-PFL-CRUSH
    when: "zone_type == 'crushing' and pfl_admissible"
    standard: ISO/TS 15066:2016
    clause: "5.5.5.4, Annex A.3, Table A.2 (quasi-static contact)"
    text: "Power and force limiting with the quasi-static (clamping) limits of Table A.2 per body region"
    recommend: [pfl]
    phase: before
  - id: M-REDUCED-SPEED
    when: "speed_exceeds_limit"
    standard: ISO/TS 15066:2016
    clause: "5.5.5.4, Annex A.3"
    text: "Reduce the TCP speed in zone $zone_id to the PFL limit $speed_limit m/s ($speed_limit_kind) with safety-rated speed monitoring"
    recommend: [reduced_speed]
    phase: before
  - id: M-AXIS-LIMITS
    when: "head_face_exposed or gap_below_iso13854"
    standard: ISO 10218-1:2011
    clause: "5.12.3 (safety-rated soft axis and space limiting)"
    text: "Exclude zone $zone_id with safety-rated software axis limits (re-run the geometry with the proposed limits)"
    recommend: [axis_limits]
    phase: before
