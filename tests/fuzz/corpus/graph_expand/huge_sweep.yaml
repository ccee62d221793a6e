experiment: huge
inputs: [{type: broad, paths: [a.csv]}]
filters:
  - plugin: madgwick
    params: {beta: {from: 0, to: 6.10345458984375, step: 0.00006103515625}, zeta_start_s: {from: 0, to: 99999, step: 1}}
