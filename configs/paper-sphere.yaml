# The paper scenario on a ball of the cube's half-edge (24 mm radius) and its
# 2.1 g: the fingertips start where they touch the cube's face centres, and
# the contact rolls over a surface of curvature 1/R (docs/model.md §2).
base: paper.yaml
set:
  object.shape: {plugin: sphere, params: {radius: 0.024}}
