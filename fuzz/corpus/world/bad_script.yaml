# expect: bad_script.yaml:11:19: error: segment ends at 1.000000 s, not after the previous one (2.000000 s)
# expect: bad_script.yaml:12:24: error: unknown key 'omgea' in 'robots[0].command.segments[2]' (did you mean 'omega'?)
duration: 3.0
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    command:
      type: twist
      segments:
        - {until: 2.0, v: 1.0}
        - {until: 1.0, v: 0.5}
        - {until: 3.0, omgea: 1.0}
