# How the torsional strain drifts (the paper's Sec. IV, docs/model.md §7):
# approach-angle asymmetry beta_1 - beta_2 x k_omega x torsion schedule
# (one way: both joints turn one revolution over 8 s, as the paper's
# alpha_d1 = -alpha_d2; oscillating: +-pi/2 swings, the same travel back and
# forth) x torsion model (the paper's full 3-vector strain, and its spin part)
# x contact (the paper's rolling; the slipping elasto-plastic patch, mu = 1,
# Hertz's patch, its in-plane moment bounded by f a: docs/model.md §8).
# 5 x 3 x 2 x 2 x 2 = 120 runs of 10 s. Analysis: studies/analyze_drift.py.
base: ../configs/paper-ramps.yaml
set:
  integrator: {plugin: radau5, params: {rtol: 1.0e-6, atol: 1.0e-9}}   # the fast path (README: which integrator)
  output.dt: 0.01
  contact.friction: {mu: 1.0, patch: hertz}
axes:
  - key: scenario.approach_angle          # [beta_1, beta_2] [rad], mean 0.474
    values: [[0.474, 0.474], [0.449, 0.499], [0.424, 0.524], [0.399, 0.549], [0.374, 0.574]]
  - {key: contact.torsion.params.k_omega, logspace: [1, 3, 3]}   # 10, 100, 1000 (area-scaled)
  - key: task.schedule
    values:
      - [{t: 1.0, torsion: [6.283185307179586, -6.283185307179586], ramp: 8.0}]
      - [{t: 1.0, torsion: [1.5707963267948966, -1.5707963267948966], ramp: 1.0},
         {t: 2.5, torsion: [-1.5707963267948966, 1.5707963267948966], ramp: 1.0},
         {t: 4.0, torsion: [1.5707963267948966, -1.5707963267948966], ramp: 1.0},
         {t: 5.5, torsion: [-1.5707963267948966, 1.5707963267948966], ramp: 1.0},
         {t: 7.0, torsion: [1.5707963267948966, -1.5707963267948966], ramp: 1.0},
         {t: 8.5, torsion: [0.0, 0.0], ramp: 1.0}]
  - key: contact.torsion.plugin
    values: [paper, spin-only]
  - key: contact.tangential.plugin
    values: [rolling, elasto-plastic]
combine: grid
