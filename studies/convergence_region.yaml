# Where does the paper's controller converge? The region over the size of
# the position step (its y offset) and of the attitude step, found by
# combine: refine on the paper scenario (rolling contact, the paper's steps
# at 1 s and 3 s), 8 s runs. A run is of the class searched for when theta~
# has not settled within convergence.attitude_tolerance (5 mrad) at the end
# (a lost contact counts too: its converged_attitude is 0).
#   torsim study studies/convergence_region.yaml -o results/convergence_region.h5
#   /usr/bin/python3 studies/plot_refine.py results/convergence_region.h5 results/convergence_region.png
base: ../configs/paper.yaml
set:
  t_end: 8
  output.series: false
combine: refine
refine: {classify: converged_attitude < 0.5, initial: 5, levels: 4}
axes:
  - {key: task.schedule.0.position_offset.1, range: [0, 0.04]}
  - {key: task.schedule.1.attitude, range: [0, 0.6]}
