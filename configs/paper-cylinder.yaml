# The paper scenario on an upright cylinder (24 mm radius, 48 mm tall, axis
# along z, 2.1 g): the fingertips touch its curved side, curved about z and
# straight along it (docs/model.md §2).
base: paper.yaml
set:
  object.shape: {plugin: cylinder, params: {radius: 0.024, height: 0.048}}
