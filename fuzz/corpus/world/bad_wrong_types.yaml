# expect: wrong_types.yaml:5:11: error: expected a number [s] for 'duration', found 'ten'
# expect: wrong_types.yaml:7:7: error: expected a number [s] for 'dt', found '1/240'
# expect: wrong_types.yaml:8:11: error: 'solver' = 'magic' is not one of: mlcp_dantzig, pgs
# expect: wrong_types.yaml:12:12: error: expected a mapping (key: value lines), found a list [robots[0].start]
duration: ten
physics:
  dt: 1/240
  solver: magic
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    start: [0, 0, 0]
