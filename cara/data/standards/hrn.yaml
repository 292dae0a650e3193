# Hazard Rating Number HRN = LO x FE x DPH x NP, CE-CON / Stuga variant [V2]
# (safety-manual.ce-con.de "Hazard Rating Numbers"; stuga.dokit.app "Hazard Rating System").
id: HRN
title: Hazard Rating Number (Steel 1990 method), CE-CON / Stuga variant
edition: CE-CON
likelihood:      # LO
  - {value: 0.033, key: almost_impossible, mark: V2}
  - {value: 1, key: highly_unlikely, mark: V2}
  - {value: 1.5, key: unlikely, mark: V2}
  - {value: 2, key: possible, mark: V2}
  - {value: 5, key: even_chance, mark: V2}
  - {value: 8, key: probable, mark: V2}
  - {value: 10, key: likely, mark: V2}
  - {value: 15, key: certain, mark: V2}
frequency:       # FE
  - {value: 0.5, key: annually, mark: V2}
  - {value: 1, key: monthly, mark: V2}
  - {value: 1.5, key: weekly, mark: V2}
  - {value: 2.5, key: daily, mark: V2}
  - {value: 4, key: hourly, mark: V2}
  - {value: 5, key: constantly, mark: V2}
harm:            # DPH
  - {value: 0.1, key: scratch_bruise, mark: V2}
  - {value: 0.5, key: laceration, mark: V2}
  - {value: 2, key: minor_fracture, mark: V2}
  - {value: 4, key: major_fracture, mark: V2}
  - {value: 6, key: loss_of_1_limb_eye, mark: V2}
  - {value: 10, key: loss_of_2_limbs_eyes, mark: V2}
  - {value: 15, key: fatality, mark: V2}
persons:         # NP: max_persons = upper bound of the row (null = no bound)
  - {value: 1, max_persons: 2, mark: V2}
  - {value: 2, max_persons: 7, mark: V2}
  - {value: 4, max_persons: 15, mark: V2}
  - {value: 8, max_persons: 50, mark: V2}
  - {value: 12, max_persons: null, mark: V2}
bands:           # upper bound inclusive; null = unbounded
  - {max: 5, key: negligible, mark: V2}
  - {max: 50, key: low, mark: V2}
  - {max: 500, key: high, mark: V2}
  - {max: null, key: unacceptable, mark: V2}
