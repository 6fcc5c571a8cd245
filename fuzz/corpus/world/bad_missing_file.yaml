# expect: missing_file.yaml:6:11: error: URDF file
# expect: no_such_robot.urdf' does not exist [robots[0].urdf]
# expect: missing_file.yaml:4:1: error: missing required key 'duration'
robots:
  - name: ghost
    urdf: no_such_robot.urdf
