parameters:
  A_eff_sl: 1.3578816198167145e-06
  A_eff_bl: 7.3929110412243355e-06
  A_eff_se: 1.423140912292154e-06
  A_eff_be: 7.748211633590617e-06
meta:
  model: M2
  mode: factors
  factors:
    load: 1.219689
    exhaust: 1.278306
  calibrated_on:
  - reference_clutch_cycle
  chi_before:
    reference_clutch_cycle: 0.20327
    pulses_big: 0.628277
    pulses_small: 0.539913
    reference_clutch_cycle_p_sup_10bar: 0.195589
    reference_clutch_cycle_p_sup_6bar: 0.328811
    slow_clutching_pwm: 0.204256
    steps_big: 0.208019
    steps_small: 0.257182
  chi_after:
    reference_clutch_cycle: 0.088445
    pulses_big: 0.467014
    pulses_small: 0.367194
    reference_clutch_cycle_p_sup_10bar: 0.086064
    reference_clutch_cycle_p_sup_6bar: 0.142965
    slow_clutching_pwm: 0.089113
    steps_big: 0.115734
    steps_small: 0.120152
