# The paper's strain restricted to the spin about the contact normal: it no
# longer resists rolling, so the cube is lost on the theta_d step; with ramps.
base: paper-ramps.yaml
set:
  contact.torsion.plugin: spin-only
