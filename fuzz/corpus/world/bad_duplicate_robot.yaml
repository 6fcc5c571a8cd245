# expect: duplicate_robot.yaml:7:5: error: duplicate robot name 'twin'
# expect: duplicate_robot.yaml:9:5: error: duplicate key 'urdf'
duration: 1.0
robots:
  - name: twin
    urdf: ../../../models/formsim_diffbot.urdf
  - name: twin
    urdf: ../../../models/formsim_diffbot.urdf
    urdf: ../../../models/formsim_diffbot.urdf
