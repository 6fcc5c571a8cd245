<?xml version="1.0"?>
<!-- expect: malformed.urdf: error: not a valid URDF -->
<robot name="malformed">
  <link name="base_link">
</robot>
