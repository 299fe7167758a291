parameters:
  A_eff_sl: 1.3938971709022887e-06
  A_eff_bl: 7.343781415367127e-06
  A_eff_se: 1.7451870689437308e-06
  A_eff_be: 7.985585740561552e-06
  td_on_sl: 3.4093741503138096e-12
  td_off_sl: 0.005886476200451668
  td_on_bl: 5.02141605478222e-13
  td_off_bl: 0.008100952924623504
  td_on_se: 4.8856896077820514e-05
  td_off_se: 1.5007649980072485e-09
  td_on_be: 4.252654511945514e-13
  td_off_be: 0.0073859937939945355
meta:
  model: M1
  mode: dead-times
  factors:
    sl: 1.252039
    bl: 1.211583
    se: 1.567578
    be: 1.317469
  trained_on:
  - mixed_valves
  - pulse_widths_big
  - pulse_widths_small
  - pulse_widths_small_p_sup_7p5bar
  - pulses_big
  - pulses_small
  - reference_clutch_cycle
  - reference_clutch_cycle_p_sup_10bar
  - reference_clutch_cycle_p_sup_6bar
  - slow_clutching_pwm
  - steps_big
  - steps_small
  chi_before:
    mixed_valves: 0.526537
    pulse_widths_big: 0.633645
    pulse_widths_small: 0.527595
    pulse_widths_small_p_sup_7p5bar: 0.515721
    pulses_big: 0.628688
    pulses_small: 0.547595
    reference_clutch_cycle: 0.197184
    reference_clutch_cycle_p_sup_10bar: 0.190993
    reference_clutch_cycle_p_sup_6bar: 0.320329
    slow_clutching_pwm: 0.182942
    steps_big: 0.184416
    steps_small: 0.250043
  chi_training:
    mixed_valves: 0.087715
    pulse_widths_big: 0.02958
    pulse_widths_small: 0.029681
    pulse_widths_small_p_sup_7p5bar: 0.032489
    pulses_big: 0.048834
    pulses_small: 0.042248
    reference_clutch_cycle: 0.05351
    reference_clutch_cycle_p_sup_10bar: 0.052254
    reference_clutch_cycle_p_sup_6bar: 0.078724
    slow_clutching_pwm: 0.035606
    steps_big: 0.035886
    steps_small: 0.037059
  chi_held_out:
    mixed_valves: 0.101967
    pulse_widths_big: 0.03148
    pulse_widths_small: 0.031268
    pulse_widths_small_p_sup_7p5bar: 0.035434
    pulses_big: 0.072939
    pulses_small: 0.044786
    reference_clutch_cycle: 0.056237
    reference_clutch_cycle_p_sup_10bar: 0.054451
    reference_clutch_cycle_p_sup_6bar: 0.090292
    slow_clutching_pwm: 0.037771
    steps_big: 0.047436
    steps_small: 0.262159
