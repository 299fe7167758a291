best:
  M1: M1 areas + dead-times
  M2: M2 areas + dead-times
variants:
- label: M1 areas
  model: M1
  mode: areas
  factors:
    sl: 1.453821
    bl: 1.451855
    se: 1.574287
    be: 1.506672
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
  - steps_small_p_sup_7p5bar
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
    steps_small_p_sup_7p5bar: 0.299711
  chi_training:
    mixed_valves: 0.178696
    pulse_widths_big: 0.308877
    pulse_widths_small: 0.211816
    pulse_widths_small_p_sup_7p5bar: 0.21731
    pulses_big: 0.271379
    pulses_small: 0.1658
    reference_clutch_cycle: 0.18437
    reference_clutch_cycle_p_sup_10bar: 0.178716
    reference_clutch_cycle_p_sup_6bar: 0.295849
    slow_clutching_pwm: 0.142947
    steps_big: 0.121872
    steps_small: 0.188025
    steps_small_p_sup_7p5bar: 0.232834
  chi_held_out:
    mixed_valves: 0.207412
    pulse_widths_big: 0.373396
    pulse_widths_small: 0.259115
    pulse_widths_small_p_sup_7p5bar: 0.267145
    pulses_big: 0.339533
    pulses_small: 0.221043
    reference_clutch_cycle: 0.202467
    reference_clutch_cycle_p_sup_10bar: 0.195506
    reference_clutch_cycle_p_sup_6bar: 0.369407
    slow_clutching_pwm: 0.155106
    steps_big: 0.135166
    steps_small: 0.228328
    steps_small_p_sup_7p5bar: 0.338145
  parameters:
    A_eff_sl: 1.6185421724091677e-06
    A_eff_bl: 8.80014207146797e-06
    A_eff_se: 1.752656818471626e-06
    A_eff_be: 9.132406281232933e-06
  folds:
    mixed_valves:
      A_eff_sl: 1.6149080008764654e-06
      A_eff_bl: 8.556118657153014e-06
      A_eff_se: 1.7498556296504248e-06
      A_eff_be: 8.925869348686909e-06
    pulse_widths_big:
      A_eff_sl: 1.618540726205351e-06
      A_eff_bl: 8.356606531971037e-06
      A_eff_se: 1.6959417162740046e-06
      A_eff_be: 8.981666297571828e-06
    pulse_widths_small:
      A_eff_sl: 1.574902111821838e-06
      A_eff_bl: 8.823250670100474e-06
      A_eff_se: 1.8339976634978521e-06
      A_eff_be: 9.062379888843755e-06
    pulse_widths_small_p_sup_7p5bar:
      A_eff_sl: 1.5839331827179153e-06
      A_eff_bl: 8.81976589159903e-06
      A_eff_se: 1.8900466699082915e-06
      A_eff_be: 9.019152495628848e-06
    pulses_big:
      A_eff_sl: 1.621474018723836e-06
      A_eff_bl: 8.321503255228694e-06
      A_eff_se: 1.7180523144150613e-06
      A_eff_be: 8.768554480029568e-06
    pulses_small:
      A_eff_sl: 1.5455973017720423e-06
      A_eff_bl: 8.83399117897468e-06
      A_eff_se: 1.6100189234256103e-06
      A_eff_be: 9.2383264028181e-06
    reference_clutch_cycle:
      A_eff_sl: 1.6182887150460628e-06
      A_eff_bl: 8.969889577835579e-06
      A_eff_se: 1.731364128860191e-06
      A_eff_be: 9.198298337136173e-06
    reference_clutch_cycle_p_sup_10bar:
      A_eff_sl: 1.6183616567669621e-06
      A_eff_bl: 8.961348550213242e-06
      A_eff_se: 1.7328947781796704e-06
      A_eff_be: 9.196468266603524e-06
    reference_clutch_cycle_p_sup_6bar:
      A_eff_sl: 1.620132860691239e-06
      A_eff_bl: 9.292105511388626e-06
      A_eff_se: 1.7099370273190541e-06
      A_eff_be: 9.439569959354919e-06
    slow_clutching_pwm:
      A_eff_sl: 1.6182037720707352e-06
      A_eff_bl: 8.942160921934874e-06
      A_eff_se: 1.737135585561563e-06
      A_eff_be: 9.285739206477339e-06
    steps_big:
      A_eff_sl: 1.6170055972101618e-06
      A_eff_bl: 8.943518923670133e-06
      A_eff_se: 1.7554332817436374e-06
      A_eff_be: 9.293169575966117e-06
    steps_small:
      A_eff_sl: 1.6783225148612826e-06
      A_eff_bl: 8.771759789353282e-06
      A_eff_se: 1.8241573448369989e-06
      A_eff_be: 9.082297954081226e-06
    steps_small_p_sup_7p5bar:
      A_eff_sl: 1.7269464953560257e-06
      A_eff_bl: 8.747782408536715e-06
      A_eff_se: 1.8188861997378086e-06
      A_eff_be: 9.092727092882564e-06
  n_simulations: 5903
- label: M1 areas + dead-times
  model: M1
  mode: dead-times
  factors:
    sl: 1.255261
    bl: 1.210532
    se: 1.485119
    be: 1.327314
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
  - steps_small_p_sup_7p5bar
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
    steps_small_p_sup_7p5bar: 0.299711
  chi_training:
    mixed_valves: 0.087549
    pulse_widths_big: 0.030344
    pulse_widths_small: 0.02786
    pulse_widths_small_p_sup_7p5bar: 0.030444
    pulses_big: 0.049554
    pulses_small: 0.04131
    reference_clutch_cycle: 0.055676
    reference_clutch_cycle_p_sup_10bar: 0.054286
    reference_clutch_cycle_p_sup_6bar: 0.081798
    slow_clutching_pwm: 0.036381
    steps_big: 0.039927
    steps_small: 0.030062
    steps_small_p_sup_7p5bar: 0.040934
  chi_held_out:
    mixed_valves: 0.101715
    pulse_widths_big: 0.032334
    pulse_widths_small: 0.029512
    pulse_widths_small_p_sup_7p5bar: 0.031749
    pulses_big: 0.074107
    pulses_small: 0.04308
    reference_clutch_cycle: 0.058842
    reference_clutch_cycle_p_sup_10bar: 0.056941
    reference_clutch_cycle_p_sup_6bar: 0.093408
    slow_clutching_pwm: 0.039919
    steps_big: 0.053117
    steps_small: 0.031913
    steps_small_p_sup_7p5bar: 0.058813
  parameters:
    A_eff_sl: 1.3974843591238312e-06
    A_eff_bl: 7.3374130154889546e-06
    A_eff_se: 1.6533858809551647e-06
    A_eff_be: 8.045261508195163e-06
    td_on_sl: 3.70204201448887e-16
    td_off_sl: 0.005810681010491816
    td_on_bl: 2.0967453887498975e-12
    td_off_bl: 0.008130830771486812
    td_on_se: 1.445309553026984e-14
    td_off_se: 0.0012777236829431783
    td_on_be: 2.847864185721903e-15
    td_off_be: 0.007204999490190102
  folds:
    mixed_valves:
      A_eff_sl: 1.4001593594934228e-06
      A_eff_bl: 7.27738425423417e-06
      A_eff_se: 1.662997877315788e-06
      A_eff_be: 7.955244749415017e-06
      td_on_sl: 2.98746284114075e-11
      td_off_sl: 0.005715825319818604
      td_on_bl: 1.8631679462467022e-15
      td_off_bl: 0.008072367355652546
      td_on_se: 2.942329149846532e-10
      td_off_se: 0.001170988025586048
      td_on_be: 1.9548029880340862e-10
      td_off_be: 0.007646917200888659
    pulse_widths_big:
      A_eff_sl: 1.3969963422767382e-06
      A_eff_bl: 7.342290164724802e-06
      A_eff_se: 1.6491556665658457e-06
      A_eff_be: 8.076361666920223e-06
      td_on_sl: 1.748675455044784e-16
      td_off_sl: 0.0058139118299263695
      td_on_bl: 2.156904439235055e-27
      td_off_bl: 0.00822136947850318
      td_on_se: 6.17764661778891e-17
      td_off_se: 0.0013195533237491633
      td_on_be: 4.045960807884139e-17
      td_off_be: 0.007343269040518578
    pulse_widths_small:
      A_eff_sl: 1.397700559136317e-06
      A_eff_bl: 7.336309893570741e-06
      A_eff_se: 1.656965211348389e-06
      A_eff_be: 8.043209807057023e-06
      td_on_sl: 1.4490757708955698e-25
      td_off_sl: 0.005855360475143276
      td_on_bl: 5.054184759717297e-22
      td_off_bl: 0.008133300949348362
      td_on_se: 3.575023708531416e-23
      td_off_se: 0.0011234281848565043
      td_on_be: 1.6922337367657008e-23
      td_off_be: 0.007214316287993944
    pulse_widths_small_p_sup_7p5bar:
      A_eff_sl: 1.3986973745377216e-06
      A_eff_bl: 7.338038861242302e-06
      A_eff_se: 1.661820064658138e-06
      A_eff_be: 8.038282193312593e-06
      td_on_sl: 3.1584184216217356e-16
      td_off_sl: 0.005766684041960891
      td_on_bl: 3.5699214748972303e-19
      td_off_bl: 0.00812839533259669
      td_on_se: 7.827735033673597e-16
      td_off_se: 0.001329037836758705
      td_on_be: 3.8593025015556763e-19
      td_off_be: 0.0072222705715813225
    pulses_big:
      A_eff_sl: 1.3970476038869745e-06
      A_eff_bl: 7.324222599134611e-06
      A_eff_se: 1.6471994510501618e-06
      A_eff_be: 8.100549180864533e-06
      td_on_sl: 4.8828569338598075e-11
      td_off_sl: 0.005806948599094657
      td_on_bl: 1.2713895040064784e-17
      td_off_bl: 0.008493697982357244
      td_on_se: 8.494338703158371e-17
      td_off_se: 0.0013639232772232372
      td_on_be: 7.372008837654834e-13
      td_off_be: 0.006685226593001365
    pulses_small:
      A_eff_sl: 1.3991303820746888e-06
      A_eff_bl: 7.334634912194e-06
      A_eff_se: 1.663412358105579e-06
      A_eff_be: 8.040309363761026e-06
      td_on_sl: 2.6382483189189424e-15
      td_off_sl: 0.005807566961865089
      td_on_bl: 9.76025224581713e-16
      td_off_bl: 0.008139800380512234
      td_on_se: 1.571338509658117e-17
      td_off_se: 0.0008517997408961043
      td_on_be: 1.5959890592330509e-18
      td_off_be: 0.007228392388141896
    reference_clutch_cycle:
      A_eff_sl: 1.3952953693714574e-06
      A_eff_bl: 7.36360346440804e-06
      A_eff_se: 1.633261379457542e-06
      A_eff_be: 8.014633077476155e-06
      td_on_sl: 1.5816934674532293e-15
      td_off_sl: 0.005854107375206871
      td_on_bl: 0.00011860145383083803
      td_off_bl: 0.008148424370659081
      td_on_se: 8.429023386022063e-14
      td_off_se: 0.0016607332493932183
      td_on_be: 1.0282121126573696e-14
      td_off_be: 0.007264330636511652
    reference_clutch_cycle_p_sup_10bar:
      A_eff_sl: 1.3954605704549284e-06
      A_eff_bl: 7.359742468302624e-06
      A_eff_se: 1.6348497464327752e-06
      A_eff_be: 8.014964152514415e-06
      td_on_sl: 3.708883763991059e-22
      td_off_sl: 0.005850600704598699
      td_on_bl: 6.69561291375201e-05
      td_off_bl: 0.008109591299414354
      td_on_se: 1.3502979154668505e-18
      td_off_se: 0.0016283261295339517
      td_on_be: 1.8231012380509352e-18
      td_off_be: 0.007264194040643039
    reference_clutch_cycle_p_sup_6bar:
      A_eff_sl: 1.3931179619808693e-06
      A_eff_bl: 7.432290498971596e-06
      A_eff_se: 1.6120180504170418e-06
      A_eff_be: 8.04888679742084e-06
      td_on_sl: 1.6020364060611909e-18
      td_off_sl: 0.005895118630028889
      td_on_bl: 0.0009303281438789464
      td_off_bl: 0.008713094358890252
      td_on_se: 1.278492148538455e-13
      td_off_se: 0.002063184076832006
      td_on_be: 1.3714289984772205e-18
      td_off_be: 0.007028145253062288
    slow_clutching_pwm:
      A_eff_sl: 1.3956135743345117e-06
      A_eff_bl: 7.333061340291046e-06
      A_eff_se: 1.641104936895004e-06
      A_eff_be: 8.115047047937365e-06
      td_on_sl: 3.4104627904878527e-25
      td_off_sl: 0.005884364377063826
      td_on_bl: 3.498782653883866e-21
      td_off_bl: 0.00814702902709506
      td_on_se: 3.3471329793565244e-23
      td_off_se: 0.0017898821873199857
      td_on_be: 2.016312615574882e-23
      td_off_be: 0.006952479198938884
    steps_big:
      A_eff_sl: 1.3963112322508015e-06
      A_eff_bl: 7.307764843588297e-06
      A_eff_se: 1.6281717996884383e-06
      A_eff_be: 8.200716526438337e-06
      td_on_sl: 1.47289141487713e-22
      td_off_sl: 0.005806491085128097
      td_on_bl: 3.542452980869544e-15
      td_off_bl: 0.008225805351575622
      td_on_se: 2.7671620289519365e-23
      td_off_se: 0.0014972792139377664
      td_on_be: 3.4040487860101954e-21
      td_off_be: 0.006582872389467523
    steps_small:
      A_eff_sl: 1.4037512839571722e-06
      A_eff_bl: 7.333249368615108e-06
      A_eff_se: 1.678447360650072e-06
      A_eff_be: 8.027793798040528e-06
      td_on_sl: 1.5903806040947153e-21
      td_off_sl: 0.005706641297034023
      td_on_bl: 9.232498234306829e-19
      td_off_bl: 0.008143968795980285
      td_on_se: 1.0959801075832469e-17
      td_off_se: 0.000889102172430977
      td_on_be: 2.137822483169484e-18
      td_off_be: 0.007262465076101095
    steps_small_p_sup_7p5bar:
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
  n_simulations: 24431
- label: M2 areas + dead-times
  model: M2
  mode: dead-times
  factors:
    sl: 1.209763
    bl: 1.22143
    se: 1.076307
    be: 1.302214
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
  - steps_small_p_sup_7p5bar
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
    steps_small_p_sup_7p5bar: 0.303347
  chi_training:
    mixed_valves: 0.113776
    pulse_widths_big: 0.120038
    pulse_widths_small: 0.090292
    pulse_widths_small_p_sup_7p5bar: 0.091816
    pulses_big: 0.116034
    pulses_small: 0.09896
    reference_clutch_cycle: 0.092301
    reference_clutch_cycle_p_sup_10bar: 0.090156
    reference_clutch_cycle_p_sup_6bar: 0.140532
    slow_clutching_pwm: 0.077248
    steps_big: 0.104022
    steps_small: 0.09727
    steps_small_p_sup_7p5bar: 0.116397
  chi_held_out:
    mixed_valves: 0.124219
    pulse_widths_big: 0.126377
    pulse_widths_small: 0.093135
    pulse_widths_small_p_sup_7p5bar: 0.102158
    pulses_big: 0.19754
    pulses_small: 0.104281
    reference_clutch_cycle: 0.095891
    reference_clutch_cycle_p_sup_10bar: 0.093648
    reference_clutch_cycle_p_sup_6bar: 0.146515
    slow_clutching_pwm: 0.0774
    steps_big: 0.131329
    steps_small: 0.101832
    steps_small_p_sup_7p5bar: 0.140608
  parameters:
    A_eff_sl: 1.3468314275791865e-06
    A_eff_bl: 7.403465308096395e-06
    A_eff_se: 1.198254825560621e-06
    A_eff_be: 7.893122520776367e-06
    td_on_sl: 0.022746807487821253
    td_off_sl: 0.02840053217287138
    td_on_bl: 0.007222886561008894
    td_off_bl: 0.014091636372665592
    td_on_se: 1.3502848297468025e-08
    td_off_se: 0.0003048128309195895
    td_on_be: 0.0026829944957140433
    td_off_be: 0.00408449665685623
  folds:
    mixed_valves:
      A_eff_sl: 1.3488259485919905e-06
      A_eff_bl: 7.337078896198433e-06
      A_eff_se: 1.202928086988852e-06
      A_eff_be: 7.799822332861698e-06
      td_on_sl: 0.022963134509115957
      td_off_sl: 0.028558679264526328
      td_on_bl: 0.007065834624547694
      td_off_bl: 0.013989989482475419
      td_on_se: 9.515344746238614e-10
      td_off_se: 0.00040335607180305136
      td_on_be: 0.004577037243374769
      td_off_be: 0.00680142680332421
    pulse_widths_big:
      A_eff_sl: 1.3466246823914918e-06
      A_eff_bl: 7.4134620547636545e-06
      A_eff_se: 1.1921183625917771e-06
      A_eff_be: 7.870278424061307e-06
      td_on_sl: 0.023865880280471374
      td_off_sl: 0.02953278168357099
      td_on_bl: 0.006254864331467343
      td_off_bl: 0.013108050567472277
      td_on_se: 6.857941576310758e-07
      td_off_se: 0.0004162423282319846
      td_on_be: 1.2147389965211136e-21
      td_off_be: 0.0020549583545039682
    pulse_widths_small:
      A_eff_sl: 1.3377386963939583e-06
      A_eff_bl: 7.4013585400153134e-06
      A_eff_se: 1.1463113742017003e-06
      A_eff_be: 7.930847744593737e-06
      td_on_sl: 0.01845830912564675
      td_off_sl: 0.02420892443968572
      td_on_bl: 0.007438367564474232
      td_off_bl: 0.014323225859388094
      td_on_se: 1.2936516656335045e-11
      td_off_se: 0.0005886102230953927
      td_on_be: 0.0026680325063930346
      td_off_be: 0.003998930425610723
    pulse_widths_small_p_sup_7p5bar:
      A_eff_sl: 1.3317723176660904e-06
      A_eff_bl: 7.394927332761351e-06
      A_eff_se: 1.1176952112942213e-06
      A_eff_be: 7.957281293254808e-06
      td_on_sl: 0.01394333083231576
      td_off_sl: 0.019597417179388486
      td_on_bl: 0.007660579048391816
      td_off_bl: 0.014579264574196109
      td_on_se: 0.000427977429450295
      td_off_se: 5.189354917799424e-17
      td_on_be: 0.0026725749202253647
      td_off_be: 0.003976838032014879
    pulses_big:
      A_eff_sl: 1.3467890214032813e-06
      A_eff_bl: 7.35374683168922e-06
      A_eff_se: 1.1957591508396929e-06
      A_eff_be: 7.985403004497411e-06
      td_on_sl: 0.022549996308470533
      td_off_sl: 0.028197794358482988
      td_on_bl: 0.0062806890617043525
      td_off_bl: 0.013165767599197574
      td_on_se: 4.972073900062149e-11
      td_off_se: 0.0004929644387253535
      td_on_be: 0.00285313774876259
      td_off_be: 1.7200093681492072e-31
    pulses_small:
      A_eff_sl: 1.3496445619132154e-06
      A_eff_bl: 7.414620919430321e-06
      A_eff_se: 1.1993655578717591e-06
      A_eff_be: 7.887416708600757e-06
      td_on_sl: 0.02894921100836027
      td_off_sl: 0.03482271431502627
      td_on_bl: 0.007035966823363711
      td_off_bl: 0.013860237038424561
      td_on_se: 1.6803330014864583e-11
      td_off_se: 0.002212983420908178
      td_on_be: 0.002639488830572673
      td_off_be: 0.004022455482543823
    reference_clutch_cycle:
      A_eff_sl: 1.3446299231085416e-06
      A_eff_bl: 7.427604215246177e-06
      A_eff_se: 1.1771404019375848e-06
      A_eff_be: 7.835605359294219e-06
      td_on_sl: 0.023303359124294463
      td_off_sl: 0.029015794485334197
      td_on_bl: 0.007506904763077267
      td_off_bl: 0.014290551101337642
      td_on_se: 3.7056653116126066e-10
      td_off_se: 0.0009226738206981541
      td_on_be: 0.00341126302043464
      td_off_be: 0.004999698039396076
    reference_clutch_cycle_p_sup_10bar:
      A_eff_sl: 1.3446916207512694e-06
      A_eff_bl: 7.4256017651368645e-06
      A_eff_se: 1.1776215288945978e-06
      A_eff_be: 7.823997526267635e-06
      td_on_sl: 0.023349689097347918
      td_off_sl: 0.02906123978704914
      td_on_bl: 0.007534496475385944
      td_off_bl: 0.014329248397036283
      td_on_se: 1.6304967030272917e-24
      td_off_se: 0.0009099061975491227
      td_on_be: 0.0029092844408115013
      td_off_be: 0.004506660321243192
    reference_clutch_cycle_p_sup_6bar:
      A_eff_sl: 1.3427400828917031e-06
      A_eff_bl: 7.470733320648357e-06
      A_eff_se: 1.1657675826933999e-06
      A_eff_be: 8.00784362143555e-06
      td_on_sl: 0.021757458756094875
      td_off_sl: 0.02748981533049846
      td_on_bl: 0.007390586692004615
      td_off_bl: 0.014011597556927356
      td_on_se: 2.32945661732525e-06
      td_off_se: 0.0011835260905094678
      td_on_be: 0.008554931214160778
      td_off_be: 0.009998920665347686
    slow_clutching_pwm:
      A_eff_sl: 1.3472253153063998e-06
      A_eff_bl: 7.405791735648827e-06
      A_eff_se: 1.1991864783973662e-06
      A_eff_be: 7.909049734684261e-06
      td_on_sl: 0.02350007297074974
      td_off_sl: 0.029161894820711715
      td_on_bl: 0.007402623584606766
      td_off_bl: 0.014271150361414351
      td_on_se: 4.299422682678922e-17
      td_off_se: 0.0003692181614511159
      td_on_be: 0.0024921489413469626
      td_off_be: 0.0038504526232974443
    steps_big:
      A_eff_sl: 1.3270308385793422e-06
      A_eff_bl: 7.36978078456575e-06
      A_eff_se: 1.1585397857599743e-06
      A_eff_be: 8.324836110700805e-06
      td_on_sl: 0.013262114841408119
      td_off_sl: 0.01899902484815484
      td_on_bl: 0.007417156480975848
      td_off_bl: 0.014386635243020083
      td_on_se: 0.04835396738869982
      td_off_se: 0.049999965185120725
      td_on_be: 0.0014707782277076445
      td_off_be: 0.0015591679654527492
    steps_small:
      A_eff_sl: 1.3587122677741074e-06
      A_eff_bl: 7.397483894470051e-06
      A_eff_se: 1.2845784722366405e-06
      A_eff_be: 7.841858923045982e-06
      td_on_sl: 0.02373714292581549
      td_off_sl: 0.029210298089403525
      td_on_bl: 0.007151183927309576
      td_off_bl: 0.014028524850042797
      td_on_se: 0.0012325551963454325
      td_off_se: 5.137504825362301e-12
      td_on_be: 0.0032025402585956573
      td_off_be: 0.004751142979489016
    steps_small_p_sup_7p5bar:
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
  n_simulations: 41527
