# ISO 13849-1 Annex A risk graph. Marks: V (read in a public source), V2 (two agree),
# M (from memory, unverified), C (computed). Source: shared/reference/standards.md §2.
id: ISO 13849-1
title: Safety of machinery - Safety-related parts of control systems - Part 1, Annex A
editions: ["2015", "2023"]
parameters:
  severity:
    S1: {text: "slight (normally reversible injury)", mark: V2}
    S2: {text: "serious (normally irreversible injury or death)", mark: V2}
  frequency:
    F1: {text: "seldom-to-less-often and/or exposure time is short", mark: V2}
    F2: {text: "frequent-to-continuous and/or exposure time is long", mark: V2}
  avoidance:
    P1: {text: "possible under specific conditions", mark: V2}
    P2: {text: "scarcely possible", mark: V2}
graph:
  - {S: S1, F: F1, P: P1, PLr: a, mark: V2}
  - {S: S1, F: F1, P: P2, PLr: b, mark: V2}
  - {S: S1, F: F2, P: P1, PLr: b, mark: V2}
  - {S: S1, F: F2, P: P2, PLr: c, mark: V2}
  - {S: S2, F: F1, P: P1, PLr: c, mark: V2}
  - {S: S2, F: F1, P: P2, PLr: d, mark: V2}
  - {S: S2, F: F2, P: P1, PLr: d, mark: V2}
  - {S: S2, F: F2, P: P2, PLr: e, mark: V2}
frequency_guidance:
  # ISO 13849-1:2015 guidance: F2 if more often than once per 15 min; F1 allowed if the
  # accumulated exposure is at most 1/20 of the operating time and not more often than 1/15 min.
  max_per_hour_f1: {value: 4.0, unit: 1/h, mark: M}
  max_exposure_fraction_f1: {value: 0.05, unit: "1", mark: M}
low_probability_downgrade:
  # ISO 13849-1:2023 Annex A: one-PL downgrade where the probability of occurrence is low.
  edition: "2023"
  levels: 1
  mark: V
