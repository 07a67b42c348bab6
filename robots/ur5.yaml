name: Universal Robots UR5
description: >-
  UR5 loaded from its URDF with meshes (example-robot-data); the URDF chain is converted to a DHM table
  (frames placed by the rules of chapter 3), the base transform takes the URDF root to R_0 and the tool
  transform takes R_6 to the URDF's tool0 frame.
# Inertial parameters, source: the URDF's <inertial> elements (example-robot-data's ur5_robot.urdf, from Universal
# Robots' ur_description: published masses, cylinders for the inertias), converted by server/models/urdf.py.
urdf: "package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
tool_link: tool0
