# expect: pioneer3dx.urdf:215:3: error: cannot be driven
duration: 1.0
robots:
  - name: p3dx
    urdf: ../../../models/thirdparty/pioneer3dx_amr/pioneer3dx.urdf
