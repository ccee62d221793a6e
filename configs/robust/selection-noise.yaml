# robust's noise model (gyro_noise, init_bias_sigma, acc_inflation, mag_inflation) on the 84 recordings of the
# smartphone development set (100 Hz, own calibration: the benchmark's input), each user scored with the set chosen
# on the other user (docs/graph.md, "Cross-validated selection"); MichelObsF, the authors' technique, is the bar.
# plugins/robust/README.md ("Hard iron learnt online") cites the tables.
#
#   attitude run configs/robust/selection-noise.yaml
base: ../tyrex/benchmark.yaml
experiment: robust-selection-noise
description: robust's noise model, chosen in sample and cross-validated by user, against MichelObsF.
filters:
  - plugin: robust
    params:
      gyro_noise: [0.0025, 0.005, 0.01]
      init_bias_sigma: [0.0025, 0.005, 0.01]
      acc_inflation: [0, 0.1, 0.5]
      mag_inflation: [10, 15, 25]
  - plugin: fourati
    name: MichelObsF
    params: {beta_mode: constant, beta: 0.3, k_acc: 2, k_mag: 1}
    gate: {threshold_uT: 15, wait_s: 2, replay_s: 3, buffer: before, replay_params: {beta: 2}}
sinks:
  - type: metrics
    metrics: [qad_mean, yaw_mean, pitch_mean, roll_mean]
    out: table
    print: false
    select: {by: user, metric: qad_mean}
