# mekf's accelerometer and magnetometer noise parameters (acc_noise, acc_inflation, mag_noise) swept around
# the defaults on the 84 recordings of the smartphone development set (100 Hz, own calibration: the
# benchmark's input), each user scored with the set chosen on the other user (docs/graph.md, "Cross-validated
# selection"); MichelObsF is the bar. docs/results-selection.md cites the tables.
#
#   attitude run configs/mekf/selection.yaml
base: ../tyrex/benchmark.yaml
experiment: mekf-selection
description: mekf's noise parameters, chosen in sample and cross-validated by user, against MichelObsF.
filters:
  - plugin: mekf
    params: {acc_noise: [0.5, 1, 1.5, 2, 3], acc_inflation: [0.25, 0.5, 1], mag_noise: [7.5, 15, 30, 60]}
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
