# A realistic nominal sensor pair, a noisy position sensor from 0.2 s, the pressure sensor
# frozen for 100 ms, one spike and a 5 ms late position signal.
seed: 42
sensors:
  p_ch: {resolution: 100.0, noise: 50.0}      # Pa
  x_pst: {resolution: 1.0e-5, noise: 0.0}     # m
faults:
  - {id: x_noise, kind: noise, target: x_pst, std: 5.0e-5, trigger: {at: 0.2}, seed: 7}
  - {id: p_frozen, kind: stuck, target: p_ch, trigger: {at: 0.3}, duration: 0.1}
  - {id: x_spike, kind: spike, target: x_pst, amplitude: 0.004, trigger: {at: 0.5}}
  - {id: x_late, kind: delay, target: x_pst, delay: 0.005, trigger: {at: 0.8}}
  - {id: p_gone, kind: dropout, target: p_ch, trigger: {on: command}}
