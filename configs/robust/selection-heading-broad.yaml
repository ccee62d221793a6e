# robust's heading and rest parameters (mag_noise, mag_ref_tau, gyro_bias_rw, zaru_noise; 0 = no zero-rate update)
# on BROAD's 13 trials, chosen in sample and cross-validated by group (undisturbed against disturbed trials) and
# leaving one trial out, against VQF (the vqf plugin, one set). Scored as BROAD does. plugins/robust/README.md
# ("Hard iron learnt online") cites the tables.
#
#   attitude run configs/robust/selection-heading-broad.yaml
experiment: robust-selection-heading-broad
description: robust's heading and rest parameters, on BROAD, chosen in sample and cross-validated by group and by trial, against VQF.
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
      mag_noise: [14, 20, 28]
      mag_ref_tau: [10, 20, 40]
      gyro_bias_rw: [2e-7, 2e-6, 2e-5]
      zaru_noise: [0, 0.005, 0.02]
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
