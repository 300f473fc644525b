# The paper scenario on a box of another aspect ratio: 48 mm between the
# faces the fingers touch (as the cube), 36 mm deep and 60 mm tall, the same
# 2.1 g. The faces are flat, so the contact is the paper's (Eqs. (2), (7));
# the inertia is not isotropic (I_x, I_y, I_z = 1.06, 1.28 and 0.78 times the cube's).
base: paper.yaml
set:
  object.shape: {plugin: box, params: {x: 0.048, y: 0.036, z: 0.060}}
