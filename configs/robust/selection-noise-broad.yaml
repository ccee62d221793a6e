# robust's noise model (gyro_noise, init_bias_sigma, acc_inflation, mag_inflation) on BROAD's 13 trials, chosen in
# sample and cross-validated by group (undisturbed against disturbed trials) and leaving one trial out, against VQF
# (the vqf plugin, one set). Scored as BROAD does. plugins/robust/README.md ("Hard iron learnt online") cites the
# tables.
#
#   attitude run configs/robust/selection-noise-broad.yaml
experiment: robust-selection-noise-broad
description: robust's noise model, on BROAD, chosen in sample and cross-validated by group and by trial, against VQF.
vars:
  DATASETS: {env: ATTITUDE_DATASETS, default: "${GRAPH_DIR}/../../../shared/datasets"}
inputs:
  - name: broad
    type: broad
    paths: ["${DATASETS}/broad/mat/*.mat"]
    fallback: ["${GRAPH_DIR}/../../datasets/broad/*.mat"]
filters:
  - plugin: robust
    params:
      gyro_noise: [0.0025, 0.005, 0.01]
      init_bias_sigma: [0.0025, 0.005, 0.01]
      acc_inflation: [0, 0.1, 0.5]
      mag_inflation: [10, 15, 25]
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
