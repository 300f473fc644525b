# Beyond one cube (issue 37, docs/model.md §2): the paper scenario on six
# shapes of the cube's x extent (the fingertips start where they touch the
# cube's face centres) and its 2.1 g:
#   the cube (48 mm), a box 48 x 36 x 60 mm, a ball of radius 24 mm, a
#   cylinder (radius 24 mm, 48 mm long) upright (axis z) and lying across the
#   fingers (axis y), an ellipsoid (24, 18, 30 mm)
# x {the paper's steps, 0.1 s min-jerk ramps} x k_omega in {10, 100, 1000}
# (area-scaled, the paper's 100 in the middle), with the rolling contact.
# 6 x 2 x 3 = 36 runs of 10 s. Analysis: studies/analyze_shapes.py.
base: ../configs/paper.yaml
set:
  output.dt: 0.005
axes:
  - key: object.shape
    values:
      - {plugin: box, params: {x: 0.048, y: 0.048, z: 0.048}}
      - {plugin: box, params: {x: 0.048, y: 0.036, z: 0.060}}
      - {plugin: sphere, params: {radius: 0.024}}
      - {plugin: cylinder, params: {radius: 0.024, height: 0.048}}
      - {plugin: cylinder, params: {radius: 0.024, height: 0.048, axis: y}}
      - {plugin: ellipsoid, params: {a: 0.024, b: 0.018, c: 0.030}}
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
