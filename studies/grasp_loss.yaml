# Where is the cube lost? The boundary over the friction coefficient and the
# attitude step's ramp time (0: the paper's step), found by combine: refine,
# on the slipping contact (paper-slip.yaml: elasto-plastic, Hertz patch) at
# k_omega = 100 (area-scaled); the other setpoint changes are 0.1 s ramps.
# A run is of the class searched for when it does not finish ok (the
# contact lost). 4 s runs (the attitude step is at 3 s).
#   torsim study studies/grasp_loss.yaml -o results/grasp_loss.h5
#   /usr/bin/python3 studies/plot_refine.py results/grasp_loss.h5 results/grasp_loss.png
base: ../configs/paper-slip.yaml
set:
  t_end: 4
  output.series: false
  task.schedule:
    - {t: 1.0, position_offset: [0.005, 0.010, 0.0], ramp: 0.1, shape: min-jerk}
    - {t: 3.0, attitude: 0.1, ramp: 0.1, shape: min-jerk}
combine: refine
refine: {classify: status, initial: 5, levels: 4}
axes:
  - {key: contact.friction.mu, range: [0.2, 5], log: true}
  - {key: task.schedule.1.ramp, range: [0, 0.3]}
