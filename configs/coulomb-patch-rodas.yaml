# Spin Coulomb friction of the patch (Hertz pressure, c_p = 3 pi/16), sharply
# regularized: a stiff mode that the Rosenbrock integrator handles ~7x
# faster than dopri5; with ramps.
base: paper-ramps.yaml
set:
  contact.torsion: {plugin: coulomb-patch, params: {mu: 1.0, epsilon: 0.01, pressure: hertz}}
  integrator: {plugin: rodas, params: {rtol: 1.0e-6, atol: 1.0e-9}}
