# The paper scenario integrated for reference quality: dopri5 (explicit
# Dormand–Prince 5(4), samples exact at the output times) at rtol 1e-8, the
# configs' default before radau5 at 1e-6 (paper.yaml). The tests that compare
# against the independent implementation and the recorded trajectories use it.
base: paper.yaml
set:
  integrator: {plugin: dopri5, params: {rtol: 1.0e-8, atol: 1.0e-10}}
