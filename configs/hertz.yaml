# Hertz normal contact (E* matched to the paper's equilibrium penetration at
# f_d) with Hunt-Crossley damping, and the energy-consistent torsion model.
base: paper.yaml
set:
  contact.normal: {plugin: hertz}
  contact.torsion.plugin: paper-consistent
