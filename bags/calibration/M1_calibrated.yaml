parameters:
  A_eff_sl: 1.365196369652562e-06
  A_eff_bl: 7.432735790330616e-06
  A_eff_se: 1.550273473012245e-06
  A_eff_be: 8.440377797511112e-06
meta:
  model: M1
  mode: factors
  factors:
    load: 1.226259
    exhaust: 1.392501
  calibrated_on:
  - reference_clutch_cycle
  chi_before:
    reference_clutch_cycle: 0.198147
    pulses_big: 0.628623
    pulses_small: 0.547799
    reference_clutch_cycle_p_sup_10bar: 0.191898
    reference_clutch_cycle_p_sup_6bar: 0.322155
    slow_clutching_pwm: 0.184299
    steps_big: 0.185959
    steps_small: 0.252173
  chi_after:
    reference_clutch_cycle: 0.05258
    pulses_big: 0.474122
    pulses_small: 0.369961
    reference_clutch_cycle_p_sup_10bar: 0.05257
    reference_clutch_cycle_p_sup_6bar: 0.077189
    slow_clutching_pwm: 0.051475
    steps_big: 0.075864
    steps_small: 0.033022
