parameters:
  A_eff_sl: 1.3629359297277058e-06
  A_eff_bl: 7.420428950739732e-06
  A_eff_se: 1.5512446613523799e-06
  A_eff_be: 8.445665378474069e-06
meta:
  model: M1
  mode: factors
  factors:
    load: 1.224229
    exhaust: 1.393373
  calibrated_on:
  - reference_clutch_cycle
  chi_before:
    reference_clutch_cycle: 0.197184
    pulses_big: 0.628691
    pulses_small: 0.547595
    reference_clutch_cycle_p_sup_10bar: 0.190993
    reference_clutch_cycle_p_sup_6bar: 0.320329
    slow_clutching_pwm: 0.182942
    steps_big: 0.184416
    steps_small: 0.250043
  chi_after:
    reference_clutch_cycle: 0.05259
    pulses_big: 0.476295
    pulses_small: 0.371615
    reference_clutch_cycle_p_sup_10bar: 0.052564
    reference_clutch_cycle_p_sup_6bar: 0.077353
    slow_clutching_pwm: 0.051464
    steps_big: 0.075603
    steps_small: 0.033608
