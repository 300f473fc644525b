# The paper scenario with smooth setpoints: each change a 0.1 s minimum-jerk
# ramp instead of a step (for models that let the cube roll freely).
base: paper.yaml
set:
  task.schedule:
    - {t: 1.0, position_offset: [0.005, 0.010, 0.0], ramp: 0.1, shape: min-jerk}
    - {t: 3.0, attitude: 0.1, ramp: 0.1, shape: min-jerk}
    - {t: 5.0, torsion: [0.7853981633974483, -0.7853981633974483], ramp: 0.1, shape: min-jerk}
    - {t: 7.0, torsion: [-0.7853981633974483, 0.7853981633974483], ramp: 0.1, shape: min-jerk}
