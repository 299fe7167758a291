# Parameters of the epc_ros nodes in the standard ROS 2 --params-file format.
# Use: epc-plant --ros-args --params-file launch_scripts/epc_params.yaml [-p name:=value ...]
# (-p after the file overrides it). Units SI; see docs/parameters.md for every parameter.
epc_plant:
  ros__parameters:
    model: M0                 # M0 | M1 | M2
    rate_hz: 1000.0           # step rate [Hz]
    model_params_file: ""     # YAML overrides, e.g. bags/calibration/M1_calibrated.yaml
    U_sup: 24.0               # supply voltage [V]
    p_sup: 950000.0           # supply pressure, absolute [Pa]
    T_sup: 293.0              # supply temperature [K]
    p_amb: 100000.0           # ambient pressure, absolute [Pa]
    T_amb: 293.0              # ambient temperature [K]
    clock_mode: node          # node (wall clock or /clock of another source) | sim (publishes /clock)
    lockstep: false           # sim mode: wait for the answer to each step
    lockstep_inputs: [sl, bl, se, be]
    lockstep_timeout: 1.0     # [s] wall
    real_time_factor: 1.0     # sim mode without lockstep
    max_catch_up: 20          # real time: late steps computed after a stall; beyond, integrated in one step
    wait_for_subscribers: 0   # start once this many nodes read the position (x_pst or joint_states)
    start_delay: 0.0          # [s] wall, after the start condition
    start_timeout: 60.0       # [s] wall: start condition not met by then: error line, exit status 3
    t_end: 0.0                # stop stepping at this simulated time [s]; 0: never

epc_controller:
  ros__parameters:
    lockstep: false           # count step times, n-th x_ref for step n (lockstep closed loop)
    rate_hz: 1000.0           # the plant's step rate [Hz]
    republish_period: 0.1     # real time: all four duty cycles again after this long [s]
    # every ControllerParams field (docs/controller_parameters.md), e.g. lambda_c: 70.0
    # t_preview: 0.1          # set-point preview [s]: subscribes epc/x_ref_preview (replay preview: 0.1)

epc_evaluator:
  ros__parameters:
    overwrite: false
    topics: [/epc/duty/sl, /epc/duty/bl, /epc/duty/se, /epc/duty/be, /epc/x_ref, /epc/state, /epc/p_ch, /epc/x_pst]
    reference_bag: ""         # bag or trace CSV to score against
    plant_node: epc_plant
    stamp_outputs: auto       # auto | clock_count | receipt
    stamp_inputs: step        # step | count | receipt
    duration: 0.0             # [s] node clock after the first message; 0: until SIGINT/SIGTERM

epc_replay:
  ros__parameters:
    rate: 1.0                 # playback speed factor
    publish_clock: false
    clock_hz: 1000.0
    lockstep: false
    rate_hz: 1000.0
    skip_repeats: true
    wait_for_subscribers: 1
    wait_for_plant: false     # timed mode: also wait for the plant's first epc/x_pst
    start_delay: 1.5
    start_timeout: 60.0       # [s] wall
    t_end: 0.0
    exit_at_end: true
    preview: 0.0              # [s] > 0: also publish epc/x_ref_preview = x_ref(t + preview)
