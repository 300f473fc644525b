# Does the contact slip? (issue 9, docs/model.md §8): the paper scenario with its
# rolling contact (friction demand only: mu changes nothing but the report)
# and with the slipping elasto-plastic patch, over
#   mu in {0.3, 0.5, 1, 2, 10} x {the paper's steps, 0.1 s min-jerk ramps}
#   x k_omega in {10, 100, 1000} (area-scaled, the paper's 100 in the middle).
# 2 x 5 x 2 x 3 = 60 runs of 10 s. Analysis: studies/analyze_slip.py.
base: ../configs/paper.yaml
set:
  output.dt: 0.005
  integrator: {plugin: radau5, params: {rtol: 1.0e-6, atol: 1.0e-9}}
axes:
  - key: contact.tangential.plugin
    values: [rolling, elasto-plastic]
  - key: contact.friction.mu
    values: [0.3, 0.5, 1.0, 2.0, 10.0]
  - key: task.schedule
    values:
      - [{t: 1.0, position_offset: [0.005, 0.010, 0.0]},
         {t: 3.0, attitude: 0.1},
         {t: 5.0, torsion: [0.7853981633974483, -0.7853981633974483]},
         {t: 7.0, torsion: [-0.7853981633974483, 0.7853981633974483]}]
      - [{t: 1.0, position_offset: [0.005, 0.010, 0.0], ramp: 0.1, shape: min-jerk},
         {t: 3.0, attitude: 0.1, ramp: 0.1, shape: min-jerk},
         {t: 5.0, torsion: [0.7853981633974483, -0.7853981633974483], ramp: 0.1, shape: min-jerk},
         {t: 7.0, torsion: [-0.7853981633974483, 0.7853981633974483], ramp: 0.1, shape: min-jerk}]
  - {key: contact.torsion.params.k_omega, values: [10, 100, 1000]}
combine: grid
