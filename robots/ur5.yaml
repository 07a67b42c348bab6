name: Universal Robots UR5
description: >-
  UR5 loaded from its URDF with meshes (example-robot-data); the URDF chain is converted to a DHM table
  (frames placed by the rules of chapter 3), the base transform takes the URDF root to R_0 and the tool
  transform takes R_6 to the URDF's tool0 frame.
urdf: "package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
tool_link: tool0
