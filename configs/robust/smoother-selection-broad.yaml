# robust-smoother's parameters on the 13 BROAD trials, chosen in sample and cross-validated by group
# (undisturbed / disturbed) and leaving one trial out, against robust and VQF. Offline rows: broad-offline*.
#
#   attitude run configs/robust/smoother-selection-broad.yaml
experiment: smoother-selection-broad
description: robust-smoother's parameters on BROAD, chosen in sample and cross-validated by group and by trial.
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
    params: {gyro_delay: [0.004, 0.0075, 0.015], smooth_mag_offset: [0.0, 0.012, 0.024], smooth_ref_prior: [false, true]}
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
