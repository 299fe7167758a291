parameters:
  A_eff_sl: 1.3974843591238312e-06
  A_eff_bl: 7.3374130154889546e-06
  A_eff_se: 1.6533858809551647e-06
  A_eff_be: 8.045261508195163e-06
  td_on_sl: 3.70204201448887e-16
  td_off_sl: 0.005810681010491816
  td_on_bl: 2.0967453887498975e-12
  td_off_bl: 0.008130830771486812
  td_on_se: 1.445309553026984e-14
  td_off_se: 0.0012777236829431783
  td_on_be: 2.847864185721903e-15
  td_off_be: 0.007204999490190102
meta:
  model: M1
  mode: dead-times
  factors:
    sl: 1.255261
    bl: 1.210532
    se: 1.485119
    be: 1.327314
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
  - steps_small_p_sup_7p5bar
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
    steps_small_p_sup_7p5bar: 0.299711
  chi_training:
    mixed_valves: 0.087549
    pulse_widths_big: 0.030344
    pulse_widths_small: 0.02786
    pulse_widths_small_p_sup_7p5bar: 0.030444
    pulses_big: 0.049554
    pulses_small: 0.04131
    reference_clutch_cycle: 0.055676
    reference_clutch_cycle_p_sup_10bar: 0.054286
    reference_clutch_cycle_p_sup_6bar: 0.081798
    slow_clutching_pwm: 0.036381
    steps_big: 0.039927
    steps_small: 0.030062
    steps_small_p_sup_7p5bar: 0.040934
  chi_held_out:
    mixed_valves: 0.101715
    pulse_widths_big: 0.032334
    pulse_widths_small: 0.029512
    pulse_widths_small_p_sup_7p5bar: 0.031749
    pulses_big: 0.074107
    pulses_small: 0.04308
    reference_clutch_cycle: 0.058842
    reference_clutch_cycle_p_sup_10bar: 0.056941
    reference_clutch_cycle_p_sup_6bar: 0.093408
    slow_clutching_pwm: 0.039919
    steps_big: 0.053117
    steps_small: 0.031913
    steps_small_p_sup_7p5bar: 0.058813
