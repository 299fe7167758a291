best:
  M1: M1 areas + dead-times
  M2: M2 areas + dead-times
variants:
- label: M1 areas
  model: M1
  mode: areas
  factors:
    sl: 1.551193
    bl: 1.443216
    se: 1.633776
    be: 1.500126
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
  chi_before:
    mixed_valves: 0.526537
    pulse_widths_big: 0.633645
    pulse_widths_small: 0.527595
    pulse_widths_small_p_sup_7p5bar: 0.515721
    pulses_big: 0.628688
    pulses_small: 0.547595
    reference_clutch_cycle: 0.197184
    reference_clutch_cycle_p_sup_10bar: 0.190993
    reference_clutch_cycle_p_sup_6bar: 0.320329
    slow_clutching_pwm: 0.182942
    steps_big: 0.184416
    steps_small: 0.250043
  chi_training:
    mixed_valves: 0.172967
    pulse_widths_big: 0.315779
    pulse_widths_small: 0.135704
    pulse_widths_small_p_sup_7p5bar: 0.145545
    pulses_big: 0.27879
    pulses_small: 0.075812
    reference_clutch_cycle: 0.188848
    reference_clutch_cycle_p_sup_10bar: 0.183116
    reference_clutch_cycle_p_sup_6bar: 0.303048
    slow_clutching_pwm: 0.146856
    steps_big: 0.116773
    steps_small: 0.265123
  chi_held_out:
    mixed_valves: 0.201105
    pulse_widths_big: 0.382714
    pulse_widths_small: 0.188541
    pulse_widths_small_p_sup_7p5bar: 0.206952
    pulses_big: 0.350165
    pulses_small: 0.115138
    reference_clutch_cycle: 0.207575
    reference_clutch_cycle_p_sup_10bar: 0.200508
    reference_clutch_cycle_p_sup_6bar: 0.37795
    slow_clutching_pwm: 0.159476
    steps_big: 0.129803
    steps_small: 0.329856
  parameters:
    A_eff_sl: 1.7269464953560257e-06
    A_eff_bl: 8.747782408536715e-06
    A_eff_se: 1.8188861997378086e-06
    A_eff_be: 9.092727092882564e-06
  folds:
    mixed_valves:
      A_eff_sl: 1.722234957896575e-06
      A_eff_bl: 8.50985611119055e-06
      A_eff_se: 1.816639358364507e-06
      A_eff_be: 8.891865100749808e-06
    pulse_widths_big:
      A_eff_sl: 1.728255216883128e-06
      A_eff_bl: 8.287789043044875e-06
      A_eff_se: 1.7457758605603193e-06
      A_eff_be: 8.940993823380415e-06
    pulse_widths_small:
      A_eff_sl: 1.6887780795925955e-06
      A_eff_bl: 8.768760297216298e-06
      A_eff_se: 1.950770838317351e-06
      A_eff_be: 8.982694991460887e-06
    pulse_widths_small_p_sup_7p5bar:
      A_eff_sl: 1.697818677366121e-06
      A_eff_bl: 8.765686485116514e-06
      A_eff_se: 2.0264408555732984e-06
      A_eff_be: 8.924296036502242e-06
    pulses_big:
      A_eff_sl: 1.7318376961095392e-06
      A_eff_bl: 8.247907627590218e-06
      A_eff_se: 1.7733196054546673e-06
      A_eff_be: 8.716758991266904e-06
    pulses_small:
      A_eff_sl: 1.6746462509751165e-06
      A_eff_bl: 8.772025776896363e-06
      A_eff_se: 1.7263560114682687e-06
      A_eff_be: 9.160757075715777e-06
    reference_clutch_cycle:
      A_eff_sl: 1.7271739962265371e-06
      A_eff_bl: 8.922857423956498e-06
      A_eff_se: 1.7914533060397395e-06
      A_eff_be: 9.167114606731339e-06
    reference_clutch_cycle_p_sup_10bar:
      A_eff_sl: 1.7272155619596515e-06
      A_eff_bl: 8.914160974592839e-06
      A_eff_se: 1.793334624801441e-06
      A_eff_be: 9.164922671631238e-06
    reference_clutch_cycle_p_sup_6bar:
      A_eff_sl: 1.7300875310677154e-06
      A_eff_bl: 9.248797087409908e-06
      A_eff_se: 1.7632351996373582e-06
      A_eff_be: 9.414902630557896e-06
    slow_clutching_pwm:
      A_eff_sl: 1.7268765892129905e-06
      A_eff_bl: 8.894417664228474e-06
      A_eff_se: 1.7987515014179226e-06
      A_eff_be: 9.254682776627845e-06
    steps_big:
      A_eff_sl: 1.7247823263033482e-06
      A_eff_bl: 8.888084218339896e-06
      A_eff_se: 1.8217840568493045e-06
      A_eff_be: 9.253599834427416e-06
    steps_small:
      A_eff_sl: 1.8282217590202928e-06
      A_eff_bl: 8.699752466883454e-06
      A_eff_se: 1.91548677057824e-06
      A_eff_be: 9.02796680379238e-06
  n_simulations: 5073
- label: M1 areas + dead-times
  model: M1
  mode: dead-times
  factors:
    sl: 1.252039
    bl: 1.211583
    se: 1.567578
    be: 1.317469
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
  chi_before:
    mixed_valves: 0.526537
    pulse_widths_big: 0.633645
    pulse_widths_small: 0.527595
    pulse_widths_small_p_sup_7p5bar: 0.515721
    pulses_big: 0.628688
    pulses_small: 0.547595
    reference_clutch_cycle: 0.197184
    reference_clutch_cycle_p_sup_10bar: 0.190993
    reference_clutch_cycle_p_sup_6bar: 0.320329
    slow_clutching_pwm: 0.182942
    steps_big: 0.184416
    steps_small: 0.250043
  chi_training:
    mixed_valves: 0.087715
    pulse_widths_big: 0.02958
    pulse_widths_small: 0.029681
    pulse_widths_small_p_sup_7p5bar: 0.032489
    pulses_big: 0.048834
    pulses_small: 0.042248
    reference_clutch_cycle: 0.05351
    reference_clutch_cycle_p_sup_10bar: 0.052254
    reference_clutch_cycle_p_sup_6bar: 0.078724
    slow_clutching_pwm: 0.035606
    steps_big: 0.035886
    steps_small: 0.037059
  chi_held_out:
    mixed_valves: 0.101967
    pulse_widths_big: 0.03148
    pulse_widths_small: 0.031268
    pulse_widths_small_p_sup_7p5bar: 0.035434
    pulses_big: 0.072939
    pulses_small: 0.044786
    reference_clutch_cycle: 0.056237
    reference_clutch_cycle_p_sup_10bar: 0.054451
    reference_clutch_cycle_p_sup_6bar: 0.090292
    slow_clutching_pwm: 0.037771
    steps_big: 0.047436
    steps_small: 0.262159
  parameters:
    A_eff_sl: 1.3938971709022887e-06
    A_eff_bl: 7.343781415367127e-06
    A_eff_se: 1.7451870689437308e-06
    A_eff_be: 7.985585740561552e-06
    td_on_sl: 3.4093741503138096e-12
    td_off_sl: 0.005886476200451668
    td_on_bl: 5.02141605478222e-13
    td_off_bl: 0.008100952924623504
    td_on_se: 4.8856896077820514e-05
    td_off_se: 1.5007649980072485e-09
    td_on_be: 4.252654511945514e-13
    td_off_be: 0.0073859937939945355
  folds:
    mixed_valves:
      A_eff_sl: 1.3995745623458103e-06
      A_eff_bl: 7.281964770478829e-06
      A_eff_se: 1.762300666745697e-06
      A_eff_be: 7.892238884472767e-06
      td_on_sl: 2.9256112572232077e-12
      td_off_sl: 0.005742671903607728
      td_on_bl: 6.1930072840658205e-12
      td_off_bl: 0.008048852253856419
      td_on_se: 0.0002240303365268395
      td_off_se: 7.899764027278646e-16
      td_on_be: 1.8388667524230575e-12
      td_off_be: 0.007848568657668923
    pulse_widths_big:
      A_eff_sl: 1.3933929810296325e-06
      A_eff_bl: 7.346306739102528e-06
      A_eff_se: 1.7401172123008954e-06
      A_eff_be: 8.008516295456857e-06
      td_on_sl: 1.3082026648552275e-27
      td_off_sl: 0.0058902673811549525
      td_on_bl: 2.3311097699248758e-35
      td_off_bl: 0.008201233816782295
      td_on_se: 7.761526740109669e-11
      td_off_se: 2.3489886638036474e-23
      td_on_be: 7.81229012937937e-39
      td_off_be: 0.0075300738173226574
    pulse_widths_small:
      A_eff_sl: 1.3958015383346306e-06
      A_eff_bl: 7.342403905846904e-06
      A_eff_se: 1.7647609310113029e-06
      A_eff_be: 7.972550081329392e-06
      td_on_sl: 3.938136491339492e-18
      td_off_sl: 0.00591094694144242
      td_on_bl: 1.9701876170092494e-21
      td_off_bl: 0.008102896587645559
      td_on_se: 0.00029775747027171263
      td_off_se: 9.061823777981814e-18
      td_on_be: 2.0065321925190193e-21
      td_off_be: 0.007427893357420373
    pulse_widths_small_p_sup_7p5bar:
      A_eff_sl: 1.3981142268422732e-06
      A_eff_bl: 7.343549844530993e-06
      A_eff_se: 1.7755457871739314e-06
      A_eff_be: 7.96296773845049e-06
      td_on_sl: 2.563230884483844e-10
      td_off_sl: 0.005802949031486389
      td_on_bl: 6.351687226871164e-08
      td_off_bl: 0.00809956336269633
      td_on_se: 0.0001531452475948602
      td_off_se: 5.815657779211548e-09
      td_on_be: 2.7301405343742713e-12
      td_off_be: 0.007450341711714909
    pulses_big:
      A_eff_sl: 1.3939335706856473e-06
      A_eff_bl: 7.330113495298204e-06
      A_eff_se: 1.7387173315041564e-06
      A_eff_be: 8.039673648459449e-06
      td_on_sl: 2.7198578949404565e-11
      td_off_sl: 0.005870562789816527
      td_on_bl: 6.848741874771087e-11
      td_off_bl: 0.008461927059418775
      td_on_se: 1.0932681759966389e-10
      td_off_se: 2.0287008038771164e-13
      td_on_be: 2.312767853690842e-12
      td_off_be: 0.006879978066538042
    pulses_small:
      A_eff_sl: 1.397783944579537e-06
      A_eff_bl: 7.33919655752921e-06
      A_eff_se: 1.7674267234644824e-06
      A_eff_be: 7.973781787990537e-06
      td_on_sl: 7.841675114574868e-19
      td_off_sl: 0.005857671965109394
      td_on_bl: 4.567971146053537e-22
      td_off_bl: 0.008115306559118938
      td_on_se: 0.0006099548619240364
      td_off_se: 6.3704979722866735e-18
      td_on_be: 3.432660688731237e-23
      td_off_be: 0.007433397562914973
    reference_clutch_cycle:
      A_eff_sl: 1.3915917909039282e-06
      A_eff_bl: 7.36932716832212e-06
      A_eff_se: 1.7204365866348576e-06
      A_eff_be: 7.970014386297704e-06
      td_on_sl: 2.7583069459375155e-10
      td_off_sl: 0.0059232624401554645
      td_on_bl: 0.0001316012301367318
      td_off_bl: 0.008136026755115752
      td_on_se: 1.0126802991143807e-13
      td_off_se: 0.000302614118095425
      td_on_be: 3.0514262910731767e-10
      td_off_be: 0.007399055862347281
    reference_clutch_cycle_p_sup_10bar:
      A_eff_sl: 1.3918602866294333e-06
      A_eff_bl: 7.365628074192098e-06
      A_eff_se: 1.723287372794965e-06
      A_eff_be: 7.970302542407962e-06
      td_on_sl: 2.7908675019465474e-23
      td_off_sl: 0.005917968398352914
      td_on_bl: 8.178359409344237e-05
      td_off_bl: 0.008098386884488152
      td_on_se: 5.470822715250052e-19
      td_off_se: 0.00025415075066241924
      td_on_be: 5.352994292054206e-20
      td_off_be: 0.007398643970957273
    reference_clutch_cycle_p_sup_6bar:
      A_eff_sl: 1.388064277658577e-06
      A_eff_bl: 7.435013407883033e-06
      A_eff_se: 1.682320286269127e-06
      A_eff_be: 8.007368017388344e-06
      td_on_sl: 3.9401656248053986e-19
      td_off_sl: 0.005987281124485626
      td_on_bl: 0.0009218489722155811
      td_off_bl: 0.008691251336783432
      td_on_se: 8.024682678290782e-18
      td_off_se: 0.0009273841393741654
      td_on_be: 1.8657597017177898e-17
      td_off_be: 0.007158199352489901
    slow_clutching_pwm:
      A_eff_sl: 1.3927895199795583e-06
      A_eff_bl: 7.342741392850948e-06
      A_eff_se: 1.7407308444073553e-06
      A_eff_be: 8.046780676959093e-06
      td_on_sl: 7.328548359105027e-23
      td_off_sl: 0.005923345805088299
      td_on_bl: 7.913982645410798e-13
      td_off_bl: 0.008104641853847539
      td_on_se: 5.24577037061014e-16
      td_off_se: 0.00014015544274144598
      td_on_be: 3.1723642693118563e-15
      td_off_be: 0.007157074293057162
    steps_big:
      A_eff_sl: 1.3945980236990217e-06
      A_eff_bl: 7.313065701307575e-06
      A_eff_se: 1.7151248760493743e-06
      A_eff_be: 8.119796435356099e-06
      td_on_sl: 2.430355638638107e-27
      td_off_sl: 0.005845150281528965
      td_on_bl: 9.72291174066158e-16
      td_off_bl: 0.008201732127514808
      td_on_se: 2.882529545152463e-22
      td_off_se: 0.0001743490643279476
      td_on_be: 1.1920210990346598e-21
      td_off_be: 0.006844101900143497
    steps_small:
      A_eff_sl: 1.1792186468650127e-06
      A_eff_bl: 7.526473141202945e-06
      A_eff_se: 1.9149140146481944e-06
      A_eff_be: 7.926689039589405e-06
      td_on_sl: 1.0383713308555349e-07
      td_off_sl: 0.010243972310726565
      td_on_bl: 0.00020839996513226245
      td_off_bl: 0.007666980014382654
      td_on_se: 0.002270301116559356
      td_off_se: 6.507301321680255e-09
      td_on_be: 3.179432309660051e-09
      td_off_be: 0.0074586491444548755
  n_simulations: 22179
- label: M2 areas + dead-times
  model: M2
  mode: dead-times
  factors:
    sl: 1.226587
    bl: 1.220206
    se: 1.278039
    be: 1.27854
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
  chi_training:
    mixed_valves: 0.113891
    pulse_widths_big: 0.119487
    pulse_widths_small: 0.085317
    pulse_widths_small_p_sup_7p5bar: 0.085252
    pulses_big: 0.115959
    pulses_small: 0.097327
    reference_clutch_cycle: 0.08924
    reference_clutch_cycle_p_sup_10bar: 0.087102
    reference_clutch_cycle_p_sup_6bar: 0.138012
    slow_clutching_pwm: 0.078481
    steps_big: 0.097235
    steps_small: 0.112055
  chi_held_out:
    mixed_valves: 0.1246
    pulse_widths_big: 0.125097
    pulse_widths_small: 0.086434
    pulse_widths_small_p_sup_7p5bar: 0.09198
    pulses_big: 0.196649
    pulses_small: 0.10418
    reference_clutch_cycle: 0.091775
    reference_clutch_cycle_p_sup_10bar: 0.089518
    reference_clutch_cycle_p_sup_6bar: 0.142615
    slow_clutching_pwm: 0.08174
    steps_big: 0.117045
    steps_small: 0.369484
  parameters:
    A_eff_sl: 1.3655612685933112e-06
    A_eff_bl: 7.396047694690824e-06
    A_eff_se: 1.4228428991055772e-06
    A_eff_be: 7.749629070762158e-06
    td_on_sl: 0.022643083768497267
    td_off_sl: 0.0279960685507453
    td_on_bl: 0.007211573533654127
    td_off_bl: 0.014084466816148476
    td_on_se: 0.003460923957571344
    td_off_se: 3.9546088858323767e-16
    td_on_be: 0.003291029522100117
    td_off_be: 0.005071762166255663
  folds:
    mixed_valves:
      A_eff_sl: 1.3699830084870037e-06
      A_eff_bl: 7.328720157372145e-06
      A_eff_se: 1.4309581290647044e-06
      A_eff_be: 7.645447648225717e-06
      td_on_sl: 0.022948835968112966
      td_off_sl: 0.028208895032992506
      td_on_bl: 0.007064053549864121
      td_off_bl: 0.013997794356071075
      td_on_se: 0.0033779657013432553
      td_off_se: 6.206363495592516e-13
      td_on_be: 0.004677581218264125
      td_off_be: 0.007319500691524174
    pulse_widths_big:
      A_eff_sl: 1.3656454406452134e-06
      A_eff_bl: 7.400342812120625e-06
      A_eff_se: 1.4168278826662398e-06
      A_eff_be: 7.694909189484695e-06
      td_on_sl: 0.02395207809946827
      td_off_sl: 0.029315461812094042
      td_on_bl: 0.006221961332528243
      td_off_bl: 0.01311258344782178
      td_on_se: 0.0033812550566277647
      td_off_se: 1.6859319680026395e-07
      td_on_be: 3.91249307807855e-23
      td_off_be: 0.002472285195223643
    pulse_widths_small:
      A_eff_sl: 1.3584901241932232e-06
      A_eff_bl: 7.395297543716731e-06
      A_eff_se: 1.3810646556418242e-06
      A_eff_be: 7.778025535757474e-06
      td_on_sl: 0.019648021260986737
      td_off_sl: 0.025078490188790575
      td_on_bl: 0.007363626322493424
      td_off_bl: 0.014245687667652128
      td_on_se: 0.0032550799376153436
      td_off_se: 8.632362602958951e-11
      td_on_be: 0.003277492453306719
      td_off_be: 0.004999641270990797
    pulse_widths_small_p_sup_7p5bar:
      A_eff_sl: 1.3516331133039144e-06
      A_eff_bl: 7.389148359003848e-06
      A_eff_se: 1.3500524310216895e-06
      A_eff_be: 7.80561935207375e-06
      td_on_sl: 0.014719929175543912
      td_off_sl: 0.02007035184623095
      td_on_bl: 0.007611218756411488
      td_off_bl: 0.014526745054110042
      td_on_se: 0.004073919333992389
      td_off_se: 9.313792361159152e-13
      td_on_be: 0.003282707276614638
      td_off_be: 0.004973613732782999
    pulses_big:
      A_eff_sl: 1.3654196497900108e-06
      A_eff_bl: 7.34771253578223e-06
      A_eff_se: 1.4172471729050943e-06
      A_eff_be: 7.825820062536527e-06
      td_on_sl: 0.021945933143141777
      td_off_sl: 0.027289753209385047
      td_on_bl: 0.006320423373341891
      td_off_bl: 0.013201899717805615
      td_on_se: 0.0032811096684179854
      td_off_se: 4.358700254350263e-11
      td_on_be: 0.0025577306183982977
      td_off_be: 2.886437874003563e-29
    pulses_small:
      A_eff_sl: 1.3728368561297723e-06
      A_eff_bl: 7.4073891087136205e-06
      A_eff_se: 1.4312610704139564e-06
      A_eff_be: 7.738778337024446e-06
      td_on_sl: 0.03256504951676705
      td_off_sl: 0.038182484181245153
      td_on_bl: 0.006741364820154311
      td_off_bl: 0.013558315211730818
      td_on_se: 0.0017955270978470802
      td_off_se: 5.276897847096193e-17
      td_on_be: 0.0033940666639930115
      td_off_be: 0.005157955657557838
    reference_clutch_cycle:
      A_eff_sl: 1.363031357343872e-06
      A_eff_bl: 7.420543251626503e-06
      A_eff_se: 1.3944109644536432e-06
      A_eff_be: 7.718618078690494e-06
      td_on_sl: 0.02358224273724708
      td_off_sl: 0.02900026758533236
      td_on_bl: 0.007471793302414237
      td_off_bl: 0.014261446824717569
      td_on_se: 0.002916804420513355
      td_off_se: 3.986536649036895e-14
      td_on_be: 0.0038239314847207835
      td_off_be: 0.005714861594695638
    reference_clutch_cycle_p_sup_10bar:
      A_eff_sl: 1.3630961913067225e-06
      A_eff_bl: 7.418633091430761e-06
      A_eff_se: 1.395194757139297e-06
      A_eff_be: 7.713927606176348e-06
      td_on_sl: 0.02361208945326635
      td_off_sl: 0.029028959216152773
      td_on_bl: 0.007492732438340342
      td_off_bl: 0.014290530068308901
      td_on_se: 0.0029314018397861683
      td_off_se: 2.6292661831733635e-21
      td_on_be: 0.00361937285811602
      td_off_be: 0.005513314547542399
    reference_clutch_cycle_p_sup_6bar:
      A_eff_sl: 1.3613042560751384e-06
      A_eff_bl: 7.453398919042474e-06
      A_eff_se: 1.3822083790179926e-06
      A_eff_be: 7.869365317510723e-06
      td_on_sl: 0.021711448447642216
      td_off_sl: 0.0271405310026486
      td_on_bl: 0.007332993917968566
      td_off_bl: 0.013998089235756602
      td_on_se: 0.002752647377221668
      td_off_se: 2.4652294836173458e-08
      td_on_be: 0.008686093032877257
      td_off_be: 0.010484737680344663
    slow_clutching_pwm:
      A_eff_sl: 1.3744555110921e-06
      A_eff_bl: 7.4062898999029765e-06
      A_eff_se: 1.4963354519602833e-06
      A_eff_be: 7.707281780674014e-06
      td_on_sl: 0.01968614245240308
      td_off_sl: 0.024716859477909824
      td_on_bl: 0.007644469028142701
      td_off_bl: 0.014492104380564228
      td_on_se: 0.005578753454754146
      td_off_se: 1.433160801635781e-23
      td_on_be: 0.0031095238691132474
      td_off_be: 0.005013567536406534
    steps_big:
      A_eff_sl: 1.358163522370955e-06
      A_eff_bl: 7.379907608728796e-06
      A_eff_se: 1.3342463228704341e-06
      A_eff_be: 8.131590401180118e-06
      td_on_sl: 0.018633850147968565
      td_off_sl: 0.02399902340665493
      td_on_bl: 0.00717626676846561
      td_off_bl: 0.014076469525310185
      td_on_se: 0.002738493168650765
      td_off_se: 5.334731258158263e-06
      td_on_be: 0.0038084214407774148
      td_off_be: 0.004407216136010278
    steps_small:
      A_eff_sl: 1.1259641778210018e-06
      A_eff_bl: 7.6166058736351515e-06
      A_eff_se: 1.9778745309391743e-06
      A_eff_be: 7.451387871587551e-06
      td_on_sl: 0.01870671481118507
      td_off_sl: 0.028634574928458553
      td_on_bl: 0.007822029406062584
      td_off_bl: 0.013951931420385715
      td_on_se: 0.011482718451161252
      td_off_se: 1.4744038466908283e-12
      td_on_be: 0.0038093501907517677
      td_off_be: 0.006295017034595665
  n_simulations: 33631
