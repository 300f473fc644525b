# The paper scenario with the energy-consistent torsion model (J_omega on the
# finger side): the energy audit closes to ~1e-10 relative.
base: paper.yaml
set:
  contact.torsion.plugin: paper-consistent
