# A chamber leak appears once the piston passes 8 mm; later the supply pressure ramps down
# to 6 bar and is then lost altogether.
seed: 1
faults:
  - id: leak
    kind: leak
    target: chamber
    area: 2.0e-7            # m^2, effective (contraction included)
    trigger: {when: "x_pst > 8 mm"}
  - id: supply_sag
    kind: supply_pressure
    target: supply
    p_sup: 6.0e5            # Pa, absolute
    ramp: 0.2               # s
    trigger: {at: 0.6}
  - id: supply_gone
    kind: supply_lost
    target: supply
    trigger: {at: 1.2}
