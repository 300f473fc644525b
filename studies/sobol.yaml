# Which parameter drives the strain's drift, and the friction it needs?
# Sobol indices (combine: sobol: Saltelli's scheme, N = 256 rows of scrambled
# Sobol points, N (d + 2) = 2,048 runs) over the approach angles, the
# torsional stiffness and damping, the grasp force and the friction
# coefficient, on the slipping contact with the smooth schedule (the paper's
# steps lose the grasp at the attitude step). Analysis:
#   torsim study studies/sobol.yaml -o results/sobol.h5
#   /usr/bin/python3 studies/sensitivity.py results/sobol.h5 strain_final strain_max mu_needed_max
# (strain_final and strain_max: the two fingers' sum; see studies/README.md).
base: ../configs/paper-slip.yaml
set:
  task.schedule:
    - {t: 1.0, position_offset: [0.005, 0.010, 0.0], ramp: 0.1, shape: min-jerk}
    - {t: 3.0, attitude: 0.1, ramp: 0.1, shape: min-jerk}
    - {t: 5.0, torsion: [0.7853981633974483, -0.7853981633974483], ramp: 0.1, shape: min-jerk}
    - {t: 7.0, torsion: [-0.7853981633974483, 0.7853981633974483], ramp: 0.1, shape: min-jerk}
  scenario.approach_angle: [0.4, 0.4]
  output.series: false
combine: sobol
samples: 256
seed: 38
axes:
  - {key: scenario.approach_angle.0, range: [0.3, 0.7]}
  - {key: scenario.approach_angle.1, range: [0.3, 0.7]}
  - {key: contact.torsion.params.k_omega, range: [10, 1000], log: true}
  - {key: contact.torsion.params.b_omega, range: [3, 300], log: true}
  - {key: task.grasp_force, range: [0.3, 1.0]}
  - {key: contact.friction.mu, range: [0.5, 2.0]}
