# The paper scenario at k_omega = 1e4 (area-scaled, 1.41 N m/rad), the stiff
# end of the drift sweeps, with the Radau IIA integrator: ~21 ms for the 10 s
# run to 1e-6 on the final state, against ~120 ms for dopri5 at its stability
# limit (docs/benchmarks.md).
base: paper.yaml
set:
  contact.torsion.params.k_omega: 1.0e4
  integrator: {plugin: radau5, params: {rtol: 1.0e-4, atol: 1.0e-7}}
