# expect: extreme_rates.yaml:9:12: error: gravity of 5000 m/s^2 is above 981 m/s^2: contacts and motors are not accurate there (worlds/README.md, 'Ranges')
# expect: extreme_rates.yaml:22:19: error: 'wheel_radius' = 1e+300 m is outside [0.001, 10] m, the sizes single-precision Bullet simulates accurately
# expect: extreme_rates.yaml:15:11: error: 'controller.period' = 1e+300 s is longer than 86400 s (a day), the longest time a world may use
# expect: extreme_rates.yaml:25:15: error: 'output.trace_rate' = 1e-300 Hz is slower than once a day (1.15741e-05 Hz), the slowest rate a world may use
# expect: extreme_rates.yaml:17:15: error: 'sensors.fix.rate' = 1e-300 Hz is slower than once a day (1.15741e-05 Hz), the slowest rate a world may use
# expect: extreme_rates.yaml:17:32: error: 'sensors.fix.latency' = 1e+300 s is longer than 86400 s (a day), the longest time a world may use
duration: 1.0
physics:
  gravity: [0, 0, -5000]
formation:
  omega_r: 0.2
  base_radius: 1.0
  edges: []
controller:
  period: 1e300
sensors:
  fix: {rate: 1e-300, latency: 1e300}
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    path_radius: 1.0
    wheel_radius: 1e300
    start: {x: 1.0, y: 0.0, yaw: 1.57}
output:
  trace_rate: 1e-300
