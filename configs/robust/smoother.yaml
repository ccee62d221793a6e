# robust-smoother (plugins/smoother) at its defaults against robust and VQF on the 13 BROAD trials: the
# smoother is non-causal (ATT_CAP_NON_CAUSAL), so its rows are in broad-offline.csv, apart from the causal
# filters' broad.csv. Goal of issue 13 part 7: at most 0.9 x offline VQF (baselines_dev.json: 2.645 -> 2.38).
#
#   attitude run configs/robust/smoother.yaml
#
# The phones: configs/robust/smoother-phones.yaml. The parameters were chosen by cross-validation
# (smoother-selection.yaml, smoother-selection-broad.yaml; plugins/smoother/README.md).
experiment: smoother
description: robust-smoother (offline) at its defaults, with robust and VQF, on the BROAD trials.
vars:
  DATASETS: {env: ATTITUDE_DATASETS, default: "${GRAPH_DIR}/../../../shared/datasets"}
inputs:
  - name: broad
    type: broad
    paths: ["${DATASETS}/broad/mat/*.mat"]
    fallback: ["${GRAPH_DIR}/../../datasets/broad/*.mat"]
filters:
  - robust
  - vqf
  - robust-smoother
sinks:
  - type: metrics
    metrics: [total_rmse, heading_rmse, inclination_rmse]
    out: broad
  - type: metrics
    metrics: [total_rmse, heading_rmse, inclination_rmse]
    out: broad-groups
    group_by: group
