# expect: overlapping_starts.yaml:7:5: error: robots 'first' and 'same_spot' (
# expect: overlapping_starts.yaml:13:5) overlap at their start poses: their collision shapes intersect at t = 0; move them apart
# expect: overlapping_starts.yaml:10:5: error: robots 'apart' and 'intersecting' (
# expect: overlapping_starts.yaml:16:5) overlap at their start poses
duration: 1.0
robots:
  - name: first
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: 1.0, y: 2.0, yaw: 0.0}
  - name: apart
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: 5.0, y: 2.0, yaw: 0.0}
  - name: same_spot
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: 1.0, y: 2.0, yaw: 0.0}
  - name: intersecting
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: 5.1, y: 2.1, yaw: 1.0}
