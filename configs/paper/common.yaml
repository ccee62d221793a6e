# What the studies of the seed paper (Michel, Fourati, Geneves, Layaida, "A comparative analysis of attitude
# estimation for pedestrian navigation with smartphones", IPIN 2015) share: the smartphone recordings, their
# own calibration (Frosio accelerometer, ellipsoid magnetometer, static gyro bias), the paper's alignment
# (200 Hz grid, the magnetometer extrapolated causally from its last two samples), and the six filters with
# the parameters of its section IV, plus the phone's own attitude. Each study's graph is this one with its
# own inputs or sinks (`base: common.yaml`).
#
# Which Madgwick: the textbook form, the plugin's defaults `gradient_frame: enu` and
# `mag_reference_scale: full`, i.e. the earth-field reference b = [0, sqrt(h_x^2 + h_y^2), h_z] (north along
# y, full size) recomputed from the measured field at every sample. That is the form of the paper's
# Algorithm 2 (its E m = [0, sqrt(E h_x^2 + E h_y^2), E h_z] in ENU) and of the authors' benchmark code. It is
# not BROAD's published Madgwick (the widely copied x-io C code: north along x, half-size reference), which
# configs/broad.yaml discusses.
experiment: paper-common
description: shared settings of the seed paper's studies

vars:
  DATASETS: {env: ATTITUDE_DATASETS, default: "${GRAPH_DIR}/../../../shared/datasets"}
  # The 84-recording development set once tools/dev-datasets.sh has unpacked it (the set-up does), else
  # the six recordings shipped unpacked; TYREX_ROOT picks any other copy (the public 126, say).
  TYREX_ROOT: {env: TYREX_ROOT, first_existing: ["${ATTITUDE_CACHE}/tyrex-dev/tyrex", "${DATASETS}/tyrex"]}

inputs:
  - name: smartphones
    type: tyrex
    root: ${TYREX_ROOT}
    wmm: ${DATASETS}/wmm
    rate_hz: 200
    alignment: extrapolate-mag
    calibration: own
    mag_perturbation: [0]

filters:
  - {plugin: mahony, name: Mahony, params: {kp: 1, ki: 0.3}}
  - {plugin: madgwick, name: Madgwick, params: {beta: 0.08, zeta: 0.003, zeta_start_s: 10}}   # textbook (ENU, full b)
  - {plugin: fourati, name: Fourati}       # lambda 1e-5; beta 5 when |‖a‖ - g| < 0.03, else 0.5
  - {plugin: martin, name: Martin}         # ka 0.7, kc 0.1, kd 0.01, kn 0.01, ko 0.01, k_sigma 0.05
  - {plugin: choukroun, name: Choukroun}   # noise parameters only
  - {plugin: renaudin, name: Renaudin}     # lambda_acc 3.92, lambda_mag 6, its own QSF detectors
  - {plugin: os, name: OS}                 # the phone's own attitude

sinks:
  - type: metrics
    metrics: [paper]
    out: table
