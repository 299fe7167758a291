rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    T_amb: '293.0'
    T_sup: '293.0'
    U_sup: '24.0'
    case: pulse_widths_small
    manoeuvre: pulse_widths_small
    model: M0
    p_amb: '100000.0'
    p_sup: '950000.0'
    state_names: 
      i_sl,v_sl,x_sl,i_bl,v_bl,x_bl,i_se,v_se,x_se,i_be,v_be,x_be,m_ch,p_ch,v_pst,x_pst
  duration:
    nanoseconds: 2600000000
  files:
  - duration:
      nanoseconds: 2600000000
    message_count: 18207
    path: pulse_widths_small.mcap
    starting_time:
      nanoseconds_since_epoch: 1767225600000000000
  message_count: 18207
  relative_file_paths:
  - pulse_widths_small.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1767225600000000000
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 2601
    topic_metadata:
      name: /epc/duty/sl
      offered_qos_profiles: []
      serialization_format: cdr
      type: std_msgs/msg/Float64
      type_description_hash: 
        RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
  - message_count: 2601
    topic_metadata:
      name: /epc/duty/bl
      offered_qos_profiles: []
      serialization_format: cdr
      type: std_msgs/msg/Float64
      type_description_hash: 
        RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
  - message_count: 2601
    topic_metadata:
      name: /epc/duty/se
      offered_qos_profiles: []
      serialization_format: cdr
      type: std_msgs/msg/Float64
      type_description_hash: 
        RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
  - message_count: 2601
    topic_metadata:
      name: /epc/duty/be
      offered_qos_profiles: []
      serialization_format: cdr
      type: std_msgs/msg/Float64
      type_description_hash: 
        RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
  - message_count: 2601
    topic_metadata:
      name: /epc/p_ch
      offered_qos_profiles: []
      serialization_format: cdr
      type: std_msgs/msg/Float64
      type_description_hash: 
        RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
  - message_count: 2601
    topic_metadata:
      name: /epc/x_pst
      offered_qos_profiles: []
      serialization_format: cdr
      type: std_msgs/msg/Float64
      type_description_hash: 
        RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
  - message_count: 2601
    topic_metadata:
      name: /epc/state
      offered_qos_profiles: []
      serialization_format: cdr
      type: std_msgs/msg/Float64MultiArray
      type_description_hash: 
        RIHS01_1025ddc6b9552d191f89ef1a8d2f60f3d373e28b283d8891ddcc974e8c55397f
  version: 9
