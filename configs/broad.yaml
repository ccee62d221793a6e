# BROAD benchmark: six filters on the BROAD trials, scored as BROAD does (RMSE of the total, heading
# and inclination error over the movement phases, NaN ground truth skipped), in degrees.
#
#   attitude run configs/broad.yaml
#
# The trials are read from ${DATASETS}/broad/mat (ATTITUDE_DATASETS, by default ../shared/datasets beside
# the checkout); without them the run uses the trial shipped in datasets/broad/ (CC BY 4.0, see its README).
#
# Which Madgwick: the textbook one (Madgwick's report), the plugin's defaults `gradient_frame: enu` and
# `mag_reference_scale: full`. BROAD's published Madgwick numbers come from the widely copied x-io C code,
# whose conventions differ: its objective is written in a north-west-up frame (north along x) and it builds
# the earth-field reference at half size (its `_2bx`/`_2bz` are really b_x/b_z; dlaidig/broad#1). The two
# forms give different estimates, so this job's Madgwick row does not equal BROAD's published values: on
# the 13 trials of ${DATASETS}/broad/mat at beta = 0.12 the textbook form averages 5.71 deg total RMSE, the
# x-io form 5.41 deg (BROAD's published 5.412); the textbook form is better on some trials and worse on
# others (tests/data/test_broad.cpp checks, on three trials, that the textbook form stays within 1 deg of
# the published value or better, and that the x-io settings reproduce it). beta = 0.12 is BROAD's TAGP,
# found for the x-io form. To reproduce the published numbers, give the Madgwick `gradient_frame: nwu,
# mag_reference_scale: half`. (Mahony's `mag_reference: measured` is that C code's re-measured reference.)
experiment: broad
description: the project's filters (robust, vqf, mekf) against Madgwick, Mahony and plain gyro integration on BROAD.

vars:
  DATASETS: {env: ATTITUDE_DATASETS, default: "${GRAPH_DIR}/../../shared/datasets"}

inputs:
  - name: broad
    type: broad
    paths: ["${DATASETS}/broad/mat/*.mat"]
    fallback: ["${GRAPH_DIR}/../datasets/broad/*.mat"]

filters:
  - plugin: madgwick
    params: {beta: 0.12, zeta: 0.0}   # BROAD's TAGP for Madgwick (no bias term); textbook form (see above)
  - plugin: mahony
    params: {kp: 0.74, ki: 0.0012, mag_reference: measured}   # BROAD's TAGP for Mahony
  - plugin: gyro
  # The project's filters at their defaults (plugins/robust/README.md; VQF as its paper; an MEKF).
  - robust
  - vqf
  - mekf
  # Offline (non-causal): robust forward and backward, fused (plugins/smoother/README.md). Scored apart from
  # the causal filters, in broad-offline.csv; its goal is offline VQF's (baselines_dev.json), not VQF's.
  - robust-smoother

sinks:
  # Columns: total = the RMSE of the whole attitude error angle; heading = of its part about the vertical
  # (yaw); inclination = of its tilt part (roll/pitch), over the movement phases, in degrees; n = samples
  # scored. The last row is each filter's mean over the trials.
  - type: metrics
    metrics: [total_rmse, heading_rmse, inclination_rmse]
    out: broad.csv
  - {type: report}   # results/broad/report.html: the tables as charts
