experiment: fuzz-param-types
inputs:
  - {type: broad, paths: [a.mat, "b/*.csv"]}
filters:
  - plugin: madgwick
    params: {beta: [0.05, 0.1], mag_reference_scale: [full, half], gradient_frame: nwu, zeta_start_s: 0}
  - plugin: gyro
    params: {gyro_bias: [[0.01, 0, 0], [0, -0.02, 1e-3]]}
  - plugin: mekf
    params: {mag_heading_only: false}
  - plugin: renaudin
    params: {qsf_window: {from: 2, to: 20, step: 3}}
  - plugin: vqf
    params: {motion_bias_estimation: yes, rest_bias_estimation: off, mag_disturbance_rejection: 1}
sinks:
  - {type: metrics, metrics: [total_rmse, heading_rmse, inclination_rmse, qad_std, yaw_mean, roll_std]}
