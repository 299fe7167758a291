parameters:
  A_eff_sl: 1.3601032526532234e-06
  A_eff_bl: 7.405006597778662e-06
  A_eff_se: 1.422384577096687e-06
  A_eff_be: 7.74409380863752e-06
meta:
  model: M2
  mode: factors
  factors:
    load: 1.221684
    exhaust: 1.277627
  calibrated_on:
  - reference_clutch_cycle
  chi_before:
    reference_clutch_cycle: 0.204642
    pulses_big: 0.628206
    pulses_small: 0.54012
    reference_clutch_cycle_p_sup_10bar: 0.196915
    reference_clutch_cycle_p_sup_6bar: 0.330919
    slow_clutching_pwm: 0.205743
    steps_big: 0.209874
    steps_small: 0.259791
  chi_after:
    reference_clutch_cycle: 0.088607
    pulses_big: 0.464914
    pulses_small: 0.365578
    reference_clutch_cycle_p_sup_10bar: 0.086226
    reference_clutch_cycle_p_sup_6bar: 0.143006
    slow_clutching_pwm: 0.089198
    steps_big: 0.11611
    steps_small: 0.120927
