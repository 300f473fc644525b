# Where is the cube lost, and how does the strain's stiffness move it? The
# grasp-loss boundary of grasp_loss.yaml over a third axis, k_omega (the
# strain potential's stiffness, area-scaled; grasp_loss.yaml holds it at 100):
# mu x the attitude step's ramp time (0: the paper's step) x k_omega, found by
# combine: refine on the slipping contact (paper-slip.yaml). A run is of the
# class searched for when it does not finish ok (the contact lost).
#   torsim study studies/grasp_loss_3d.yaml -o results/grasp_loss_3d.h5
#   /usr/bin/python3 studies/plot_refine.py results/grasp_loss_3d.h5 results/grasp_loss_3d.png
base: ../configs/paper-slip.yaml
set:
  t_end: 4
  output.series: false
  task.schedule:
    - {t: 1.0, position_offset: [0.005, 0.010, 0.0], ramp: 0.1, shape: min-jerk}
    - {t: 3.0, attitude: 0.1, ramp: 0.1, shape: min-jerk}
combine: refine
refine: {classify: status, initial: 5, levels: 3}
axes:
  - {key: contact.friction.mu, range: [0.2, 5], log: true}
  - {key: task.schedule.1.ramp, range: [0, 0.3]}
  - {key: contact.torsion.params.k_omega, range: [10, 1000], log: true}
