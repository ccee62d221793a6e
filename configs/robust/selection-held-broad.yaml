# robust's held-reading parameters on BROAD's 13 trials, chosen in sample and cross-validated by group
# (undisturbed against disturbed trials) and leaving one trial out, against VQF (the vqf plugin, one set).
# BROAD holds no reading, so every set scores the same (held_after 0 is the filter without the feature). plugins/robust/README.md cites the tables.
#
#   attitude run configs/robust/selection-held-broad.yaml
experiment: robust-selection-held-broad
description: robust's held-reading parameters on BROAD, chosen in sample and cross-validated by group and by trial, against VQF.
vars:
  DATASETS: {env: ATTITUDE_DATASETS, default: "${GRAPH_DIR}/../../../shared/datasets"}
inputs:
  - name: broad
    type: broad
    paths: ["${DATASETS}/broad/mat/*.mat"]
    fallback: ["${GRAPH_DIR}/../../datasets/broad/*.mat"]
filters:
  - plugin: robust
    params: {held_after: [0, 0.1, 0.2], held_gyro_noise: [0.5, 2, 5]}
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
