# The standard fault campaign (epc-faults, docs/ecu.md): 12 operating points x 10 random clutch
# profiles, each a nominal run and 16 faults at 0.4 s: 2040 scenarios of 0.8 s on M1.
model: M1
duration: 0.8
seed: 0
profiles: 10
operating_points:
  p_sup: [6.0e5, 8.0e5, 10.0e5]
  T_amb: [263.0, 313.0]
  U_sup: [12.0, 24.0]
ecu:
  flow_monitors: "on"  # M1 plant, the operating point told: the ECU's model matches
  timeout_reaction: safe_position
faults:
  - {kind: stuck_closed, target: [sl, bl, se, be], at: 0.4}
  - {kind: stuck_open, target: [sl, be], at: 0.4}
  - {kind: area_factor, target: bl, factor: 0.2, at: 0.4}
  - {kind: leak, target: chamber, area: 3.0e-6, at: 0.4}
  - {kind: supply_lost, at: 0.4}
  - {kind: supply_pressure, p_sup: 3.0e5, at: 0.4}
  - {kind: dropout, target: [x_pst, p_ch], at: 0.4}
  - {kind: stuck, target: x_pst, at: 0.4}
  - {kind: bias, target: x_pst, bias: 0.05, at: 0.4}
  - {kind: bias, target: p_ch, bias: -1.0e6, at: 0.4}
  - {kind: setpoint_loss, at: 0.4}
