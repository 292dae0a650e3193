# Hazard identification findings (ISO 12100:2010 5.4, Annex B). No determinations here.
cara_rules: 1
rules:
  - id: HZ-IMPACT
    when: "zone_type == 'impact'"
    standard: ISO 12100:2010
    clause: "5.4, Annex B Table B.1 (mechanical: impact)"
    text: "Transient contact (impact) of robot $robot_id with $body_regions in zone $zone_id"
  - id: HZ-CRUSH
    when: "zone_type == 'crushing'"
    standard: ISO 12100:2010
    clause: "5.4, Annex B Table B.1 (mechanical: crushing)"
    text: "Quasi-static clamping (crushing) of $body_regions between robot $robot_id and $clamping_objects"
  - id: HZ-HEAD-FACE
    when: "head_face_exposed"
    standard: ISO/TS 15066:2016
    clause: "Annex A, Table A.2 (no transient limit for skull, forehead and face)"
    text: "Head or face can be reached in zone $zone_id: contact with the head and face is never acceptable"
  - id: HZ-GAP-ISO13854
    when: "gap_below_iso13854"
    standard: ISO 13854:2017
    clause: "4, Table 1 (minimum gaps)"
    text: "Gap $min_gap_mm mm to $clamping_objects is below the ISO 13854 minimum of $required_gap_mm mm for the body parts in zone $zone_id (null = gap unknown)"
  - id: HZ-TOOL-EDGES
    when: "tool_edges != 'blunt'"
    standard: ISO 12100:2010
    clause: "6.2.2.1 (sharp edges and corners), Annex B (cutting, stabbing)"
    text: "The tool of robot $robot_id is $tool_edges: cutting or puncture injuries"
  - id: HZ-SPEED-LIMIT
    when: "speed_exceeds_limit"
    standard: ISO/TS 15066:2016
    clause: "5.5.5.4, Annex A.3, Table A.2 (transient: 2 × quasi-static; clamping: quasi-static as is)"
    text: "TCP speed $tcp_speed m/s exceeds the ISO/TS 15066 $speed_limit_kind limit $speed_limit m/s (force and pressure, contact area $contact_area_cm2 cm²) for the regions in zone $zone_id"
  - id: HZ-FORCE-UNKNOWN
    when: "zone_type == 'crushing' and not max_force_known"
    standard: ISO/PAS 5672:2023
    clause: "measurement of collaborative contact forces and pressures"
    text: "Quasi-static clamping forces of robot $robot_id are not known: compliance with ISO/TS 15066 Table A.2 is not demonstrable without measurement per ISO/PAS 5672"
  - id: HZ-STOP-DEFAULT
    when: "stopping_is_default"
    standard: ISO 10218-1:2011
    clause: "Annex B (stopping time and distance metric)"
    text: "Stopping data of robot $robot_id are model defaults: measure them (worst case of speed, payload, extension)"
  - id: HZ-PFL-NOT-ADMISSIBLE
    when: "not pfl_admissible"
    standard: ISO/TS 15066:2016
    clause: "5.5.5.4, Annex A, Table A.2 (no transient limit for skull, forehead and face)"
    text: "Power and force limiting is not admissible in zone $zone_id: the skull, forehead or face can be reached (or clamped); contact must be prevented by design, guards or safety-rated space limiting"
