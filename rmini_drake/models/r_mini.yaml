# r_mini: the one source of truth for the robot model.
#
# `rmini model generate` turns this file into rmini_drake/models/r_mini.urdf; a test fails when the
# committed URDF and the generator disagree. Edit numbers here, never in the URDF.
#
# Kinematics: Craig's *modified* DH convention,
#     T_{i-1,i} = Rx(alpha_{i-1}) * Tx(a_{i-1}) * Rz(theta_i) * Tz(d_i),
# so row i holds alpha_{i-1}, a_{i-1}, d_i. This is the reading settled in
# docs/DESIGN.md §2: the paper's Table 1 read with its own eq. 3.2 (standard DH)
# makes joints 1 and 2 coaxial (Jacobian rank 5 everywhere), and read in modified DH
# as printed its wrist axes miss each other by 0.391 m and the eq. 4.1 poses are out of
# reach. Moving the 0.391 m from d5 to d4 (a likely row slip) gives a Pieper arm (axes
# 4, 5, 6 meet in one point, as the paper's Fig. 2 claims) that reaches both eq. 4.1
# poses exactly. Joint value q_i = theta_i (no offsets), so q = 0 is the DH zero, not a
# natural pose: there the upper arm points backwards and the wrist is below the floor.
# The tool frame is DH frame 6 (the wrist centre), exposed as the frame `r_mini_tool`.
name: r_mini
tool_frame: r_mini_tool
dh_convention: modified
dh:
  # alpha_{i-1} [deg], a_{i-1} [m], d_i [m]
  - {joint: joint1, alpha_deg: 0.0, a: 0.0, d: 0.196}
  - {joint: joint2, alpha_deg: -90.0, a: 0.0, d: 0.0}
  - {joint: joint3, alpha_deg: 0.0, a: -0.373, d: 0.0}
  - {joint: joint4, alpha_deg: -90.0, a: -0.08, d: 0.391}
  - {joint: joint5, alpha_deg: -90.0, a: 0.0, d: 0.0}
  - {joint: joint6, alpha_deg: -90.0, a: 0.0, d: 0.0}

# Joint limits. The paper gives none; these are choices for a hobby-grade arm.
#  - Position limits are centred on each joint's natural mid pose *in DH coordinates*:
#    joint 2 on "upper arm vertical" (q2 = pi/2), joint 3 on "forearm straight"
#    (q3 = pi/2), joint 5 on "wrist straight" (q5 = pi), each +-2.6 rad (+-149 deg)
#    (+-2.2 rad for the wrist pitch), which is what printed yokes with cable runs allow.
#    Centring them there (rather than +-pi about the DH zero) lets the shoulder pass
#    through "upper arm horizontal forward" (q2 = pi), so both the elbow-up and the
#    elbow-down IK branches of the eq. 4.1 poses can be joined over the §4.1 wall;
#    with +-pi about zero, the elbow-down pair cannot be (joint 2 would cross -pi).
#    Joints 1, 4, 6 (base yaw, forearm roll, tool roll) get +-pi.
#  - Velocity limits: geared NEMA-17 steppers on the shoulder group (about 70 deg/s),
#    hobby servos on the wrist (about 115 deg/s loaded).
#  - Acceleration limits: what those actuators follow without skipping steps under
#    the arm's own inertia; used by the trajectory time-parameterisation.
#  - Effort limits: joint 2 carries about 1.7 kg at up to 0.4 m (about 7 N m static),
#    so 12 N m leaves margin; the others scale down with the load they carry.
joints:
  joint1: {lower: -3.14159265, upper: 3.14159265, velocity: 1.2, acceleration: 3.0, effort: 6.0}
  joint2: {lower: -1.02840735, upper: 4.17159265, velocity: 1.2, acceleration: 3.0, effort: 12.0}
  joint3: {lower: -1.02840735, upper: 4.17159265, velocity: 1.2, acceleration: 3.0, effort: 6.0}
  joint4: {lower: -3.14159265, upper: 3.14159265, velocity: 2.0, acceleration: 6.0, effort: 2.0}
  joint5: {lower: 0.94159265, upper: 5.34159265, velocity: 2.0, acceleration: 6.0, effort: 2.0}
  joint6: {lower: -3.14159265, upper: 3.14159265, velocity: 2.0, acceleration: 6.0, effort: 1.0}

# Links: mass [kg] (printed PLA shell at ~30 % infill plus the actuator it carries) and
# geometry in the link's own DH frame. Each shape is both the visual and the collision
# geometry; the inertia is computed from the shapes as a solid of uniform density with
# the link's mass (a plausible, not measured, distribution).
# Shapes: cylinder {radius, length} (axis = local z), box {size: [x, y, z]},
# sphere {radius}; placed with xyz [m] and rpy [rad].
links:
  r_mini_base:  # fixed to the world at the origin; carries the joint-1 stepper
    mass: 1.5
    color: [0.25, 0.25, 0.28, 1.0]
    shapes:
      - {cylinder: {radius: 0.07, length: 0.10}, xyz: [0, 0, 0.05], rpy: [0, 0, 0]}
  r_mini_link1:  # shoulder turret; carries the joint-2 stepper
    mass: 0.9
    color: [0.85, 0.45, 0.10, 1.0]
    shapes:
      - {cylinder: {radius: 0.06, length: 0.13}, xyz: [0, 0, -0.035], rpy: [0, 0, 0]}
  r_mini_link2:  # upper arm, 0.373 m along -x2; carries the joint-3 stepper
    mass: 0.7
    color: [0.90, 0.90, 0.92, 1.0]
    shapes:
      - {cylinder: {radius: 0.05, length: 0.10}, xyz: [0, 0, 0], rpy: [0, 0, 0]}
      - {cylinder: {radius: 0.032, length: 0.30}, xyz: [-0.1865, 0, 0], rpy: [0, 1.5707963267948966, 0]}
  r_mini_link3:  # elbow (0.08 m offset along -x3) and forearm (0.391 m along +y3)
    mass: 0.6
    color: [0.85, 0.45, 0.10, 1.0]
    shapes:
      - {cylinder: {radius: 0.045, length: 0.09}, xyz: [0, 0, 0], rpy: [0, 0, 0]}
      - {box: {size: [0.08, 0.06, 0.06]}, xyz: [-0.04, 0, 0], rpy: [0, 0, 0]}
      - {cylinder: {radius: 0.03, length: 0.27}, xyz: [-0.08, 0.165, 0], rpy: [1.5707963267948966, 0, 0]}
  r_mini_link4:  # forearm roll yoke, up to the wrist centre at the frame-4 origin
    mass: 0.25
    color: [0.90, 0.90, 0.92, 1.0]
    shapes:
      - {cylinder: {radius: 0.03, length: 0.055}, xyz: [0, 0, -0.0725], rpy: [0, 0, 0]}
  r_mini_link5:  # wrist pitch housing, centred on the wrist centre
    mass: 0.15
    color: [0.85, 0.45, 0.10, 1.0]
    shapes:
      - {cylinder: {radius: 0.028, length: 0.06}, xyz: [0, 0, 0], rpy: [0, 0, 0]}
  r_mini_link6:  # tool flange, 0.03-0.07 m out along the tool axis z6
    mass: 0.05
    color: [0.25, 0.25, 0.28, 1.0]
    shapes:
      - {cylinder: {radius: 0.022, length: 0.04}, xyz: [0, 0, 0.05], rpy: [0, 0, 0]}

# Named configurations [rad], joint1..joint6. Tests check each is inside the limits and
# free of self-collision and floor contact; the eq. 4.1 IK solutions are also free of
# the §4.1 wall.
configurations:
  # Upper arm vertical, forearm horizontal pointing forward, wrist straight.
  home: [0.0, 1.5707963267948966, 3.141592653589793, 0.0, 3.141592653589793, 0.0]
