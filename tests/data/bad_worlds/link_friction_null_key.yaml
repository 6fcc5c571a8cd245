# expect: link_friction_null_key.yaml:8:9: error: a key must be a plain name, not a null
duration: 1.0
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    friction:
      links:
        : {lateral: 0.1}
