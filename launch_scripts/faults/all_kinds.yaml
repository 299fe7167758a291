# One fault of every kind (docs/faults.md); each acts for 50 ms in turn.
seed: 3
sensors:
  p_ch: {resolution: 10.0}
faults:
  - {id: sl_closed, kind: stuck_closed, target: sl, trigger: {at: 0.05}, duration: 0.05}
  - {id: be_open, kind: stuck_open, target: be, trigger: {at: 0.35}, duration: 0.05}
  - {id: bl_clogged, kind: area_factor, target: bl, factor: 0.3, trigger: {at: 0.10}, duration: 0.05}
  - {id: se_slow, kind: slow_armature, target: se, extra_on: 0.005, extra_off: 0.010, trigger: {at: 0.55}}
  - {id: sl_coil, kind: coil_open, target: sl, trigger: {at: 0.15}, duration: 0.05}
  - {id: leak, kind: leak, target: chamber, area: 1.0e-7, trigger: {at: 0.20}, duration: 0.05}
  - {id: p_sup_low, kind: supply_pressure, target: supply, p_sup: 7.0e5, trigger: {at: 0.25}, duration: 0.05}
  - {id: supply_off, kind: supply_lost, target: supply, trigger: {when: "p_ch > 5 bar"}, duration: 0.05}
  - {id: p_bias, kind: bias, target: p_ch, bias: 2.0e4, trigger: {at: 0.40}, duration: 0.05}
  - {id: x_gain, kind: gain, target: x_pst, gain: 1.1, trigger: {at: 0.45}, duration: 0.05}
  - {id: x_noise, kind: noise, target: x_pst, std: 1.0e-4, seed: 11, trigger: {at: 0.50}, duration: 0.05}
  - {id: p_quant, kind: quantisation, target: p_ch, resolution: 5.0e3, trigger: {at: 0.60}, duration: 0.05}
  - {id: x_stuck, kind: stuck, target: x_pst, trigger: {at: 0.65}, duration: 0.05}
  - {id: p_drop, kind: dropout, target: p_ch, trigger: {at: 0.70}, duration: 0.05}
  - {id: x_spike, kind: spike, target: x_pst, amplitude: 0.002, trigger: {at: 0.75}}
  - {id: x_delay, kind: delay, target: x_pst, delay: 0.01, trigger: {at: 0.80}, duration: 0.05}
