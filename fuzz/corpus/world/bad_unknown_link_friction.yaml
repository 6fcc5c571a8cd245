# expect: unknown_link_friction.yaml:8:9: error: friction override for link 'caster_link', which
duration: 1.0
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    friction:
      links:
        caster_link: {lateral: 0.1}
