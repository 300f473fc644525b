# The first study to try: 8 runs of 1 s simulated (k_omega x approach angle),
# what the tests use too. About 2 s on 2 cores.
#   build/bin/torsim study studies/smoke.yaml -o results/smoke.h5
base: ../configs/paper-ramps.yaml
set:
  integrator: {plugin: radau5, params: {rtol: 1.0e-6, atol: 1.0e-9}}   # the fast path (README: which integrator)
  t_end: 1.0
  output.dt: 0.01
axes:
  - {key: contact.torsion.params.k_omega, logspace: [1, 3, 4]}   # 10 .. 1000 (area-scaled)
  - {key: scenario.approach_angle, values: [[0.474, 0.474], [0.40, 0.55]]}   # [rad]
combine: grid
