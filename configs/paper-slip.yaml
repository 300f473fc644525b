# The paper scenario with a contact that can slip (docs/model.md §8): the
# elasto-plastic patch in series with the paper's strain, silicone-like
# friction mu = 1 (Hertzian pressure over the patch, Hertz's radius), the
# in-plane moment bounded by f a, radau5 (the bristles are stiff). With the
# paper's steps the grasp is lost at the attitude step (t = 3.05 s: the step
# needs mu ~ 7 and a rolling ratio ~ 35, studies/README.md); with the ramps of
# paper-ramps.yaml it holds, slides for ~0.5 s and tilts for 1-4 s.
base: paper.yaml
set:
  contact.tangential: {plugin: elasto-plastic, params: {stiffness: 2000, damping: 0.2}}
  contact.friction: {mu: 1.0, patch: hertz}
  integrator: {plugin: radau5, params: {rtol: 1.0e-6, atol: 1.0e-9}}
