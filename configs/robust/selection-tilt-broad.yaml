# robust's accelerometer and latency parameters (acc_noise, acc_lowpass, gyro_delay) on BROAD's 13 trials,
# chosen in sample and cross-validated by group (undisturbed against disturbed trials) and leaving one trial
# out, against VQF (the vqf plugin, one set). Scored as BROAD does. plugins/robust/README.md cites the tables.
#
#   attitude run configs/robust/selection-tilt-broad.yaml
experiment: robust-selection-tilt-broad
description: robust's accelerometer and latency parameters on BROAD, chosen in sample and cross-validated by group and by trial, against VQF.
vars:
  DATASETS: {env: ATTITUDE_DATASETS, default: "${GRAPH_DIR}/../../../shared/datasets"}
inputs:
  - name: broad
    type: broad
    paths: ["${DATASETS}/broad/mat/*.mat"]
    fallback: ["${GRAPH_DIR}/../../datasets/broad/*.mat"]
filters:
  - plugin: robust
    params: {acc_noise: [1.5, 3, 6], acc_lowpass: [0.5, 1, 2], gyro_delay: [0, 0.0075, 0.015]}
  - plugin: vqf
sinks:
  - type: metrics
    metrics: [total_rmse, heading_rmse, inclination_rmse]
    out: broad
    print: false
    select: {by: group, metric: total_rmse}
  - type: metrics
    metrics: [total_rmse]
    out: broad-loo
    print: false
    select: {by: recording, metric: total_rmse}
