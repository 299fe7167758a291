# False alarms (epc-faults, docs/ecu.md): 1020 nominal closed-loop runs of 1 s on M1 across the
# operating range (30 operating points x 34 random clutch profiles), no faults.
model: M1
duration: 1.0
seed: 1000
profiles: 34
operating_points:
  p_sup: [6.0e5, 7.0e5, 8.0e5, 9.0e5, 10.0e5]
  T_amb: [263.0, 288.0, 313.0]
  U_sup: [12.0, 24.0]
ecu:
  flow_monitors: "on"  # M1 plant, the operating point told: the ECU's model matches
