# Each torsion model on the paper scenario (0.1 s ramps, so that the models
# that let the cube roll freely keep it). Analysis: studies/analyze_models.py.
base: ../configs/paper-ramps.yaml
set:
  integrator: {plugin: radau5, params: {rtol: 1.0e-6, atol: 1.0e-9}}   # the fast path (README: which integrator)
  output.dt: 0.005
axes:
  - key: contact.torsion
    values:
      - {plugin: paper}
      - {plugin: paper-consistent}
      - {plugin: spin-only}
      - {plugin: viscous}
      - {plugin: coulomb-patch}
      - {plugin: lugre-spin}
      - {plugin: none}
combine: grid
