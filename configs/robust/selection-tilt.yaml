# How robust's accelerometer and latency parameters were checked: acc_noise (the phone-sized effective
# accelerometer noise), acc_lowpass (its world-frame low-pass) and gyro_delay (the gyro's latency the output
# is extrapolated by) swept around the defaults on the 84 recordings of the smartphone development set (100 Hz,
# own calibration: the benchmark's input), each user scored with the set chosen on the other user (docs/graph.md,
# "Cross-validated selection"). MichelObsF, the authors' technique, is the bar. plugins/robust/README.md cites
# the tables.
#
#   attitude run configs/robust/selection-tilt.yaml
base: ../tyrex/benchmark.yaml
experiment: robust-selection-tilt
description: robust's accelerometer and latency parameters, chosen in sample and cross-validated by user, against MichelObsF.
filters:
  - plugin: robust
    params: {acc_noise: [1.5, 3, 6], acc_lowpass: [0.5, 1, 2], gyro_delay: [0, 0.0075, 0.015]}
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
