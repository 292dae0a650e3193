# ISO 13849-1 PL verification (simplified method) and IEC 62061 SIL bands.
# Marks: V (read in a public source), V2 (two agree), M (one source or memory: unverified),
# C (computed). Source: shared/reference/safety-functions.md (section numbers below).
id: ISO 13849-1
title: Safety of machinery - Safety-related parts of control systems - Part 1, PL verification
editions: ["2015", "2023"]
# §1.1: PL bands by PFH (1/h), [lo, hi).
pl_bands:
  a: {lo: 1.0e-5, hi: 1.0e-4, mark: V2}
  b: {lo: 3.0e-6, hi: 1.0e-5, mark: V2}
  c: {lo: 1.0e-6, hi: 3.0e-6, mark: V2}
  d: {lo: 1.0e-7, hi: 1.0e-6, mark: V2}
  e: {lo: 1.0e-8, hi: 1.0e-7, mark: V2}
# §1.1: values below 1e-8 reported as PL e (an implementation choice).
below_e: {value: e, mark: M}
# §1.2: MTTFd bands per channel, years; [lo, hi) except High [30, 100].
mttfd_bands:
  low: {lo: 3.0, hi: 10.0, mark: V2}
  medium: {lo: 10.0, hi: 30.0, mark: V2}
  high: {lo: 30.0, hi: 100.0, mark: V2}
mttfd_min_years: {value: 3.0, mark: M}          # below 3 y: not acceptable for any category
mttfd_cap_years: {value: 100.0, mark: V2}
mttfd_cap_cat4_years:
  "2015": {value: 2500.0, mark: V2}
  "2023": {value: 2500.0, mark: M}
# §1.3: DC bands (fractions).
dc_bands:
  none: {lo: 0.0, hi: 0.60, mark: V2}
  low: {lo: 0.60, hi: 0.90, mark: V2}
  medium: {lo: 0.90, hi: 0.99, mark: V2}
  high: {lo: 0.99, hi: 1.0, mark: V2}
# §1.3: minimum DCavg band by category, as used with Figure 5.
dc_min_by_category: {B: none, "1": none, "2": low, "3": low, "4": high, mark: M}
# Highest PL a category can reach (ISO 13849-1 6.2: B ≤ b, 1 ≤ c, 2 ≤ d). Memory.
pl_max_by_category: {B: b, "1": c, "2": d, "3": e, "4": e, mark: M}
# §1.6: CCF score needed for categories 2, 3 and 4 (all-or-nothing measures, max 100).
ccf_min_score: {value: 65, categories: ["2", "3", "4"], mark: V2}
ccf_measures:
  separation: {points: 15, text: "separation/segregation of signal paths", mark: V2}
  diversity: {points: 20, text: "diversity (technologies, physical principles)", mark: M}
  overvoltage_protection: {points: 15, text: "protection against over-voltage, over-pressure, over-current, over-temperature", mark: M}
  well_tried_components: {points: 5, text: "components used are well-tried", mark: M}
  fmea: {points: 5, text: "assessment/analysis (FMEA results used to avoid CCF)", mark: M}
  competence: {points: 5, text: "competence/training of designers", mark: M}
  emc_contamination: {points: 25, text: "environmental: contamination prevention and EMC", mark: M}
  other_environment: {points: 10, text: "environmental: temperature, shock, vibration, humidity", mark: M}
# §1.4: Figure 5 single-value reading. Columns "<category>/<DC band>"; rows MTTFd band;
# null = not covered. Per-cell marks: V for the five PL c cells, M for the rest.
figure5:
  columns: ["B/none", "1/none", "2/low", "2/medium", "3/low", "3/medium", "4/high"]
  low:    [{pl: a, mark: M}, {pl: null, mark: M}, {pl: a, mark: M}, {pl: b, mark: M}, {pl: b, mark: M}, {pl: c, mark: V}, {pl: null, mark: M}]
  medium: [{pl: b, mark: M}, {pl: null, mark: M}, {pl: b, mark: M}, {pl: c, mark: V}, {pl: c, mark: V}, {pl: d, mark: M}, {pl: null, mark: M}]
  high:   [{pl: null, mark: M}, {pl: c, mark: V}, {pl: c, mark: V}, {pl: d, mark: M}, {pl: d, mark: M}, {pl: d, mark: M}, {pl: e, mark: M}]
# §1.5: Cat B and Cat 1: PFH = 1/(MTTFd · 8760 h) exactly (Annex K columns).
hours_per_year: {value: 8760, mark: V2}
# §1.7: Table 11 (2015): PL_low, N_low limit; more than the limit lowers the result one PL.
table11:
  mark: V2
  rows:
    a: {max_n: 3, above: null}
    b: {max_n: 2, above: a}
    c: {max_n: 2, above: b}
    d: {max_n: 3, above: c}
    e: {max_n: 3, above: d}
# §1.8: B10d -> MTTFd = B10d / (0.1 n_op); T10d = B10d / n_op.
b10d_fraction: {value: 0.1, mark: V2}
t10d: {mark: M}
mission_time_years: {value: 20, mark: V2}
# §2: IEC 62061:2021 SIL bands (high demand / continuous), PFH [lo, hi).
sil_bands:
  SIL 1: {lo: 1.0e-6, hi: 1.0e-5, mark: V2}
  SIL 2: {lo: 1.0e-7, hi: 1.0e-6, mark: V2}
  SIL 3: {lo: 1.0e-8, hi: 1.0e-7, mark: V2}
sil_max: {value: SIL 3, mark: M}
# ISO 13849-1 Table 4 correspondence PL -> SIL (PL a: none).
pl_to_sil: {a: null, b: SIL 1, c: SIL 1, d: SIL 2, e: SIL 3, mark: M}
