# robust's magnetometer latency estimator (mag_delay_offset, mag_delay_memory) and the clean field's bias learning
# (mag_clean_norm_tol, 0 = off) on BROAD's 13 trials, chosen in sample and cross-validated by group (undisturbed
# against disturbed trials) and leaving one trial out, against VQF (the vqf plugin, one set). Scored as BROAD does.
# plugins/robust/README.md ("Hard iron learnt online") cites the tables.
#
#   attitude run configs/robust/selection-latency-broad.yaml
experiment: robust-selection-latency-broad
description: robust's magnetometer latency estimator and the clean field's bias learning, on BROAD, chosen in sample and cross-validated by group and by trial, against VQF.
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
      mag_delay_offset: [-0.02, -0.012, -0.005]
      mag_delay_memory: [10, 30, 100]
      mag_clean_norm_tol: [0, 2, 4]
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
