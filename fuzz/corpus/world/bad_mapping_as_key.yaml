# expect: mapping_as_key.yaml:3:3: error: a key must be a plain name, not a mapping
duration: 1.0
? {x: 1}
: 2
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
