rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  relative_file_paths:
  - reference_clutch_cycle.mcap
  duration:
    nanoseconds: 2000000000
  starting_time:
    nanoseconds_since_epoch: 1767225600000000000
  message_count: 14007
  topics_with_message_count:
  - topic_metadata:
      name: /epc/duty/sl
      type: std_msgs/msg/Float64
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
    message_count: 2001
  - topic_metadata:
      name: /epc/duty/bl
      type: std_msgs/msg/Float64
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
    message_count: 2001
  - topic_metadata:
      name: /epc/duty/se
      type: std_msgs/msg/Float64
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
    message_count: 2001
  - topic_metadata:
      name: /epc/duty/be
      type: std_msgs/msg/Float64
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
    message_count: 2001
  - topic_metadata:
      name: /epc/p_ch
      type: std_msgs/msg/Float64
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
    message_count: 2001
  - topic_metadata:
      name: /epc/x_pst
      type: std_msgs/msg/Float64
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
    message_count: 2001
  - topic_metadata:
      name: /epc/state
      type: std_msgs/msg/Float64MultiArray
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_1025ddc6b9552d191f89ef1a8d2f60f3d373e28b283d8891ddcc974e8c55397f
    message_count: 2001
  compression_format: ''
  compression_mode: ''
  files:
  - path: reference_clutch_cycle.mcap
    starting_time:
      nanoseconds_since_epoch: 1767225600000000000
    duration:
      nanoseconds: 2000000000
    message_count: 14007
  custom_data:
    model: M0
    U_sup: '24.0'
    p_sup: '950000.0'
    T_sup: '293.0'
    p_amb: '100000.0'
    T_amb: '293.0'
    state_names: i_sl,v_sl,x_sl,i_bl,v_bl,x_bl,i_se,v_se,x_se,i_be,v_be,x_be,m_ch,p_ch,v_pst,x_pst
    manoeuvre: reference_clutch_cycle
    case: reference_clutch_cycle
  ros_distro: epc_ros
