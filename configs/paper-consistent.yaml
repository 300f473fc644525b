# The paper scenario with the energy-consistent torsion model (J_omega on the
# finger side): the energy audit closes to ~1e-10 relative.
# Integrated for reference quality (dopri5 at rtol 1e-8, as
# paper-reference.yaml): the audit closes only as far as the integrator's
# error, which at the configs' default (radau5, rtol 1e-6) is ~5e-9 relative.
base: paper.yaml
set:
  integrator: {plugin: dopri5, params: {rtol: 1.0e-8, atol: 1.0e-10}}
  contact.torsion.plugin: paper-consistent
