# A world whose robot blows up (wheel joint damping 1e9 N*m*s/rad): the physics health check must stop
# the run with status "failed", exit 1 and a message naming the robot, tick, time and quantity.
name: exploding_world
duration: 5.0
robots:
  - name: boom
    urdf: exploding_diffbot.urdf
    command:
      type: twist
      segments:
        - {until: 5.0, v: 0.5, omega: 0.0}
