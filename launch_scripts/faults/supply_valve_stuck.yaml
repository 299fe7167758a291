# The big load valve jams shut during the disengagement of the reference clutch cycle
# (epc-sim --model M0 --duty launch_scripts/manoeuvres/reference_clutch_cycle.csv --faults ...).
faults:
  - id: bl_stuck
    kind: stuck_closed
    target: bl
    trigger: {at: 0.1}
    duration: 0.1
