parameters:
  A_eff_sl: 1.3655612685933112e-06
  A_eff_bl: 7.396047694690824e-06
  A_eff_se: 1.4228428991055772e-06
  A_eff_be: 7.749629070762158e-06
  td_on_sl: 0.022643083768497267
  td_off_sl: 0.0279960685507453
  td_on_bl: 0.007211573533654127
  td_off_bl: 0.014084466816148476
  td_on_se: 0.003460923957571344
  td_off_se: 3.9546088858323767e-16
  td_on_be: 0.003291029522100117
  td_off_be: 0.005071762166255663
meta:
  model: M2
  mode: dead-times
  factors:
    sl: 1.226587
    bl: 1.220206
    se: 1.278039
    be: 1.27854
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
    mixed_valves: 0.531919
    pulse_widths_big: 0.644635
    pulse_widths_small: 0.531286
    pulse_widths_small_p_sup_7p5bar: 0.517866
    pulses_big: 0.628273
    pulses_small: 0.539913
    reference_clutch_cycle: 0.20327
    reference_clutch_cycle_p_sup_10bar: 0.195589
    reference_clutch_cycle_p_sup_6bar: 0.328811
    slow_clutching_pwm: 0.204256
    steps_big: 0.208019
    steps_small: 0.257182
  chi_training:
    mixed_valves: 0.113891
    pulse_widths_big: 0.119487
    pulse_widths_small: 0.085317
    pulse_widths_small_p_sup_7p5bar: 0.085252
    pulses_big: 0.115959
    pulses_small: 0.097327
    reference_clutch_cycle: 0.08924
    reference_clutch_cycle_p_sup_10bar: 0.087102
    reference_clutch_cycle_p_sup_6bar: 0.138012
    slow_clutching_pwm: 0.078481
    steps_big: 0.097235
    steps_small: 0.112055
  chi_held_out:
    mixed_valves: 0.1246
    pulse_widths_big: 0.125097
    pulse_widths_small: 0.086434
    pulse_widths_small_p_sup_7p5bar: 0.09198
    pulses_big: 0.196649
    pulses_small: 0.10418
    reference_clutch_cycle: 0.091775
    reference_clutch_cycle_p_sup_10bar: 0.089518
    reference_clutch_cycle_p_sup_6bar: 0.142615
    slow_clutching_pwm: 0.08174
    steps_big: 0.117045
    steps_small: 0.369484
