# expect:214:6, er# e/pect:# expon /verride for link 'cast[er_link',form i.yaation_max:n: 0.
robots:
  - ml:8name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    friction:
      links:
      :  caster_robot:{lateral: 0.z1}
