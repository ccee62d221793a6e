# robust-smoother's parameters on the 13 BROAD trials, chosen in sample and cross-validated by group
# (undisturbed / disturbed) and leaving one trial out, against robust and VQF. Offline rows: broad-offline*.
#
#   attitude run configs/robust/smoother-selection-broad.yaml
experiment: smoother-selection-broad
description: robust-smoother's passes' heading clip, accelerometer noise and norm gate on BROAD, chosen in sample and cross-validated by group and by trial.
vars:
  DATASETS: {env: ATTITUDE_DATASETS, default: "${GRAPH_DIR}/../../../shared/datasets"}
inputs:
  - name: broad
    type: broad
    paths: ["${DATASETS}/broad/mat/*.mat"]
    fallback: ["${GRAPH_DIR}/../../datasets/broad/*.mat"]
filters:
  - plugin: robust
  - plugin: vqf
  - plugin: robust-smoother
    params: {mag_clip: [0.25, 0.35], acc_noise: [2, 3], mag_norm_tol: [10, 15]}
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
