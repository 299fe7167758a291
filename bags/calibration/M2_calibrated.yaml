parameters:
  A_eff_sl: 1.3177386919072197e-06
  A_eff_bl: 7.35849883731333e-06
  A_eff_se: 1.0371695356974333e-06
  A_eff_be: 7.175123721269159e-06
  td_on_sl: 0.003976827199981323
  td_off_sl: 0.006230196627763465
  td_on_bl: 0.008656611195592597
  td_off_bl: 0.007395651625087526
  td_on_se: 0.003976827199981323
  td_off_se: 0.006230196627763465
  td_on_be: 0.008656611195592597
  td_off_be: 0.007395651625087526
  valve_coils: 1.0
meta:
  model: M2
  mode: coils
  factors:
    sl: 1.183631
    bl: 1.214011
    se: 0.931616
    be: 1.183758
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
    steps_small_p_sup_7p5bar: 0.303347
  chi_training:
    mixed_valves: 0.113615
    pulse_widths_big: 0.140245
    pulse_widths_small: 0.097177
    pulse_widths_small_p_sup_7p5bar: 0.097579
    pulses_big: 0.116449
    pulses_small: 0.106659
    reference_clutch_cycle: 0.091639
    reference_clutch_cycle_p_sup_10bar: 0.08964
    reference_clutch_cycle_p_sup_6bar: 0.141609
    slow_clutching_pwm: 0.079445
    steps_big: 0.076983
    steps_small: 0.091643
    steps_small_p_sup_7p5bar: 0.105772
  chi_held_out:
    mixed_valves: 0.11554
    pulse_widths_big: 0.149556
    pulse_widths_small: 0.097311
    pulse_widths_small_p_sup_7p5bar: 0.099814
    pulses_big: 0.12504
    pulses_small: 0.11521
    reference_clutch_cycle: 0.095357
    reference_clutch_cycle_p_sup_10bar: 0.093859
    reference_clutch_cycle_p_sup_6bar: 0.144522
    slow_clutching_pwm: 0.080048
    steps_big: 0.077125
    steps_small: 0.092744
    steps_small_p_sup_7p5bar: 0.108522
