# mekf's accelerometer and magnetometer noise parameters on BROAD's 13 trials, chosen in sample and
# cross-validated by group (undisturbed against disturbed trials) and leaving one trial out, against VQF.
# docs/results-selection.md cites the tables.
#
#   attitude run configs/mekf/selection-broad.yaml
experiment: mekf-selection-broad
description: mekf's noise parameters on BROAD, chosen in sample and cross-validated by group and by trial, against VQF.
vars:
  DATASETS: {env: ATTITUDE_DATASETS, default: "${GRAPH_DIR}/../../../shared/datasets"}
inputs:
  - name: broad
    type: broad
    paths: ["${DATASETS}/broad/mat/*.mat"]
    fallback: ["${GRAPH_DIR}/../../datasets/broad/*.mat"]
filters:
  - plugin: mekf
    params: {acc_noise: [0.5, 1, 1.5, 2, 3], acc_inflation: [0.25, 0.5, 1], mag_noise: [7.5, 15, 30, 60]}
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
