# Published safety data of components cara knows, for PL verification (cara.risk.plverify).
# Each entry: pl, category, pfh (1/h; `pfh_bound: true` = the manufacturer gives an upper
# bound "< pfh"), sil (IEC 62061 SIL CL where published), source (URL), mark (V = two
# independent public sources agree, M = one source: unverified).
# From shared/reference/safety-functions.md §1.9. Anything not listed here is unknown:
# cara asks for the datasheet value, it never assumes one.
schema: cara.safety_data/1
components:
  ur_safety_function:
    name: Universal Robots safety function (safety controller, each safety function and safety I/O)
    pl: d
    category: "3"
    pfh: 1.8e-7
    pfh_bound: true
    certificate: TÜV NORD 44 207 14097610
    source: >-
      UR user manuals, safety functions table (PL d, Cat 3, PFH < 1.8e-7 per safety function):
      https://www.universal-robots.com/manuals/EN/HTML/SW10_11/Content/prod-usr-man/complianceUR15/PolyScopeX_sections/safetyFunctionsAndinterfaces/safety_functions_table1_psx.htm ;
      https://www.universal-robots.com/manuals/EN/HTML/SW5_22/Content/prod-usr-man/complianceUR7e/H_g5_sections/safetyFunctionsAndinterfaces/safety_functions_table1_g5_en.htm
    note: >-
      Published for the e-Series and current UR robots; cara's ur3/ur5/ur10 models have CB3
      kinematics: check the figures in your controller's own manual.
    mark: V
  pilz_pnoz_s4_1:
    name: Pilz PNOZ s4.1 safety relay (instantaneous contacts)
    pl: e
    category: "4"
    pfh: 2.31e-9
    sil: SIL 3
    mission_time_years: 20
    source: >-
      Pilz PNOZ s4.1 operating manual, safety characteristic data:
      https://azmanual.top/manuals/647240/pilz-pnoz-s41-c-48-240vacdc-3-n_o-1-n_c-pnoz-s41-c-24vdc-3-n_o-1-n_c-pnoz-s41-48-240vacdc-3-n_o-1-n_c-pnoz-s41-24vdc-3-n_o-1-n_c.html?page=18; same figures in the PNOZ c1 manual
      https://azmanual.top/manuals/745126/pilz-pnoz-c1-24vdc-3n_o-1n_c.html?page=13
    mark: V
  pilz_pnoz_c1:
    name: Pilz PNOZ c1 safety relay (instantaneous contacts)
    pl: e
    category: "4"
    pfh: 2.31e-9
    sil: SIL 3
    mission_time_years: 20
    source: >-
      Pilz PNOZ c1 operating manual, safety characteristic data:
      https://azmanual.top/manuals/745126/pilz-pnoz-c1-24vdc-3n_o-1n_c.html?page=13
    mark: V
  pilz_pnoz_m_b0_1:
    name: Pilz PNOZmulti PNOZ m B0.1 base unit
    pl: e
    category: "4"
    pfh: 4.74e-10
    source: "Pilz PNOZ m B0.1 manual: https://www.easymanua.ls/pilz/pnoz-m-b0-1/manual?p=41"
    mark: M
  sick_detem4:
    name: SICK deTem4 multibeam safety light beam (Type 4 AOPD)
    pl: e
    category: "4"
    pfh: 6.6e-9
    mission_time_years: 20
    source: "SICK deTem4 Core operating instructions: https://manualshive.com/en/manual/sick/detem4-core-a-p/detem4-core-a-p_operating-instructions-manual_1264593-98.html"
    mark: M
  type3_laser_scanner:
    name: Safety laser scanner, Type 3 (IEC 61496-3), generic
    pl: d
    category: "3"
    sil: SIL 2
    source: >-
      Type 3 safety laser scanners are PL d, Cat 3, SIL 2:
      https://industrialsafetysensor.com/blog/safety-laser-scanners/ ;
      https://www.kyautomation.com/news/3169.html (no public PFH: enter the datasheet value)
    mark: V
# Robot models whose built-in safety functions use a component above.
robots:
  ur3: ur_safety_function
  ur5: ur_safety_function
  ur10: ur_safety_function
