# expect: invalid_utf8.yaml:5:12: error: invalid UTF-8 (byte 0xff): a world or sweep file must be UTF-8 text
duration: 1.0
name: utf8
robots:
  - name: rÿ1
    urdf: ../../../models/formsim_diffbot.urdf
