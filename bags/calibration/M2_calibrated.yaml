parameters:
  A_eff_sl: 1.3468314275791865e-06
  A_eff_bl: 7.403465308096395e-06
  A_eff_se: 1.198254825560621e-06
  A_eff_be: 7.893122520776367e-06
  td_on_sl: 0.022746807487821253
  td_off_sl: 0.02840053217287138
  td_on_bl: 0.007222886561008894
  td_off_bl: 0.014091636372665592
  td_on_se: 1.3502848297468025e-08
  td_off_se: 0.0003048128309195895
  td_on_be: 0.0026829944957140433
  td_off_be: 0.00408449665685623
meta:
  model: M2
  mode: dead-times
  factors:
    sl: 1.209763
    bl: 1.22143
    se: 1.076307
    be: 1.302214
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
    mixed_valves: 0.113776
    pulse_widths_big: 0.120038
    pulse_widths_small: 0.090292
    pulse_widths_small_p_sup_7p5bar: 0.091816
    pulses_big: 0.116034
    pulses_small: 0.09896
    reference_clutch_cycle: 0.092301
    reference_clutch_cycle_p_sup_10bar: 0.090156
    reference_clutch_cycle_p_sup_6bar: 0.140532
    slow_clutching_pwm: 0.077248
    steps_big: 0.104022
    steps_small: 0.09727
    steps_small_p_sup_7p5bar: 0.116397
  chi_held_out:
    mixed_valves: 0.124219
    pulse_widths_big: 0.126377
    pulse_widths_small: 0.093135
    pulse_widths_small_p_sup_7p5bar: 0.102158
    pulses_big: 0.19754
    pulses_small: 0.104281
    reference_clutch_cycle: 0.095891
    reference_clutch_cycle_p_sup_10bar: 0.093648
    reference_clutch_cycle_p_sup_6bar: 0.146515
    slow_clutching_pwm: 0.0774
    steps_big: 0.131329
    steps_small: 0.101832
    steps_small_p_sup_7p5bar: 0.140608
