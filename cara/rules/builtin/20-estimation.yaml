# Determinations of the ISO 12100:2010 5.5.2 risk elements. Where several rules set the same
# element, the worst value wins; where none does, cara assumes the worst value and warns.
cara_rules: 1
rules:
  # --- severity of harm
  - id: SEV-HEAD-FACE
    when: "head_face_exposed"
    standard: ISO/TS 15066:2016
    clause: "Annex A, Table A.2"
    text: "Head/face contact: worst severity (S2, Se 4)"
    sets: {severity: irreversible_major}
  - id: SEV-CRUSH-HEAD-BODY
    when: "gap_below_iso13854 and required_gap_mm >= 300"
    standard: ISO 13854:2017
    clause: "4, Table 1"
    text: "Head or trunk can be crushed in a gap below $required_gap_mm mm: worst severity"
    sets: {severity: irreversible_major}
  - id: SEV-CRUSH-LIMB
    when: "gap_below_iso13854"
    standard: ISO 13854:2017
    clause: "4, Table 1"
    text: "Limbs or fingers can be crushed in a gap below $required_gap_mm mm: irreversible injury"
    sets: {severity: irreversible_minor}
  - id: SEV-TOOL-EDGES
    when: "tool_edges != 'blunt'"
    standard: ISO 12100:2010
    clause: "6.2.2.1, Annex B"
    text: "An $tool_edges tool raises the severity to irreversible injury"
    sets: {severity: irreversible_minor}
  - id: SEV-IMPACT-OVER-LIMIT
    when: "zone_type == 'impact' and speed_exceeds_limit"
    standard: ISO/TS 15066:2016
    clause: "5.5.5.4, Annex A.3"
    text: "Impact above the transient-contact speed limit: irreversible injury possible"
    sets: {severity: irreversible_minor}
  - id: SEV-IMPACT-WITHIN-LIMIT
    when: "zone_type == 'impact' and not speed_exceeds_limit and not head_face_exposed and tool_edges == 'blunt'"
    standard: ISO/TS 15066:2016
    clause: "Annex A (limits at pain onset / AIS 1)"
    text: "Blunt impact within the ISO/TS 15066 limits: reversible (first aid)"
    sets: {severity: first_aid}
  - id: SEV-CRUSH-FORCE-UNKNOWN
    when: "zone_type == 'crushing' and not max_force_known"
    standard: ISO/TS 15066:2016
    clause: "5.5.5.4, Annex A.3 (quasi-static contact)"
    text: "Clamping force not demonstrable: irreversible injury assumed"
    sets: {severity: irreversible_minor}
  - id: SEV-CRUSH-FORCE-OVER
    when: "zone_type == 'crushing' and max_force_known and not force_within_limit"
    standard: ISO/TS 15066:2016
    clause: "Annex A, Table A.2"
    text: "Clamping force $max_force N above the quasi-static limit $force_limit N"
    sets: {severity: irreversible_minor}
  - id: SEV-CRUSH-SPEED-OVER
    when: "zone_type == 'crushing' and speed_exceeds_limit"
    standard: ISO/TS 15066:2016
    clause: "5.5.5.4, Annex A.3, Table A.2 (quasi-static contact)"
    text: "TCP speed $tcp_speed m/s above the quasi-static clamping limit $speed_limit m/s: the peak clamping force exceeds Table A.2"
    sets: {severity: irreversible_minor}
  - id: SEV-CRUSH-FORCE-WITHIN
    when: "zone_type == 'crushing' and force_within_limit and not speed_exceeds_limit and not gap_below_iso13854 and not head_face_exposed and tool_edges == 'blunt'"
    standard: ISO/TS 15066:2016
    clause: "Annex A, Table A.2"
    text: "Clamping force $max_force N within the quasi-static limit $force_limit N: reversible"
    sets: {severity: first_aid}
  # --- probability of occurrence of the hazardous event
  - id: PROB-WORST-CASE
    when: "not ('ssm' in measures)"
    standard: ISO 13849-1:2023
    clause: "Annex A.1 (worst-case probability of occurrence, 100 %)"
    text: "No safety-rated detection prevents the contact: probability very high"
    sets: {probability: very_high}
  - id: PROB-SSM
    when: "'ssm' in measures"
    standard: ISO/TS 15066:2016
    clause: "5.5.4 (speed and separation monitoring)"
    text: "A safety-rated scanner stops the robot before contact: probability rarely, provided the SSM safety function meets the PLr of this hazard (a control-system measure: no ISO 13849-1:2023 PLr reduction)"
    sets: {probability: rarely}
  # --- possibility of avoidance
  - id: AV-SLOW-ROOM
    when: "tcp_speed <= 0.25 and not clamping"
    standard: ISO 13849-1:2015
    clause: "A.2.3 (P1: slow motion, room to retreat)"
    text: "TCP speed $tcp_speed m/s <= 0.25 m/s and room to step back: avoidance likely (P1)"
    sets: {avoidance: likely}
  - id: AV-FAST
    when: "tcp_speed > 0.25 and not clamping"
    standard: ISO 13849-1:2015
    clause: "A.2.3"
    text: "TCP speed $tcp_speed m/s > 0.25 m/s: avoidance scarcely possible (P2)"
    sets: {avoidance: rarely}
  - id: AV-CLAMPED
    when: "clamping"
    standard: ISO 13849-1:2015
    clause: "A.2.3"
    text: "A clamped person cannot step back: avoidance impossible"
    sets: {avoidance: impossible}
