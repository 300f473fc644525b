# A LuGre bristle model of the spin: the strain is bounded by the patch's
# friction limits, so it cannot drift without bound; with ramps.
base: paper-ramps.yaml
set:
  contact.torsion: {plugin: lugre-spin, params: {mu: 1.0, mu_s: 1.2}}
