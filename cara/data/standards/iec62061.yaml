# IEC 62061 Annex A SIL assignment. Source: shared/reference/standards.md §3.
id: IEC 62061
title: Safety of machinery - Functional safety of safety-related control systems, Annex A
edition: "2021"
severity:        # Se
  - {value: 4, key: irreversible_major, text: "irreversible: death, losing an eye or arm", mark: V}
  - {value: 3, key: irreversible_minor, text: "irreversible: broken limb(s), losing finger(s)", mark: V}
  - {value: 2, key: medical, text: "reversible: requires attention from a medical practitioner", mark: V}
  - {value: 1, key: first_aid, text: "reversible: first aid", mark: V}
frequency:       # Fr, for exposure duration > 10 min; max_interval_h = upper bound of the row
  - {value: 5, max_interval_h: 1.0, text: "<= 1 h", reducible: false, mark: V}
  - {value: 5, max_interval_h: 24.0, text: "> 1 h to <= 1 day", reducible: true, mark: V}
  - {value: 4, max_interval_h: 336.0, text: "> 1 day to <= 2 weeks", reducible: true, mark: V}
  - {value: 3, max_interval_h: 8760.0, text: "> 2 weeks to <= 1 year", reducible: true, mark: V}
  - {value: 2, max_interval_h: null, text: "> 1 year", reducible: true, mark: V}
short_duration_s: {value: 600, unit: s, text: "exposure < 10 min: Fr may be reduced by one level", mark: V}
probability:     # Pr
  - {value: 5, key: very_high, text: "very high", mark: M}
  - {value: 4, key: likely, text: "likely", mark: M}
  - {value: 3, key: possible, text: "possible", mark: M}
  - {value: 2, key: rarely, text: "rarely", mark: M}
  - {value: 1, key: negligible, text: "negligible", mark: M}
avoidance:       # Av
  - {value: 5, key: impossible, text: "impossible", mark: V}
  - {value: 3, key: rarely, text: "rarely / seldom", mark: V}
  - {value: 1, key: likely, text: "probable", mark: V}
class_bands: [[3, 4], [5, 7], [8, 10], [11, 13], [14, 15]]
# SIL matrix: rows Se, columns the class bands above. "-" = no SIL required, OM = other measures.
sil_matrix:
  mark: M
  rows:
    4: [SIL 2, SIL 2, SIL 2, SIL 3, SIL 3]
    3: ["-", OM, SIL 1, SIL 2, SIL 3]
    2: ["-", "-", OM, SIL 1, SIL 2]
    1: ["-", "-", "-", OM, SIL 1]
