# Built-in robot models of cara: where the description comes from, the flange frame, and
# datasheet figures. Every figure names its source. Figures marked `default: true` are cara's
# conservative assumptions (long stop time, long stop distance, high speed), not
# manufacturer data: replace them with measured values in the layout (`stopping`,
# `tcp_speed`). SI units: m, kg, s, m/s.
schema: cara.robots.datasheets/1
models:
  ur3:
    title: Universal Robots UR3 (CB3 kinematics)
    description: {kind: urdf, file: ur_description/urdf/ur3_robot.urdf}
    flange: tool0
    # How cara.envs drives it in MuJoCo: the joints its IK moves (every joint of the model),
    # the end-effector body (the TCP without a tool), the start pose (tool down, elbow up; rad).
    sim:
      arm_joints: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint,
                   wrist_2_joint, wrist_3_joint]
      ee: tool0
      home: [0.0, -1.9, 1.9, -1.5708, -1.5708, 0.0]
    figures:
      reach: {value: 0.500, unit: m, source: "UR3 CB3 technical specifications (reach 500 mm)"}
      payload: {value: 3.0, unit: kg, source: "UR3 CB3 technical specifications"}
      max_tcp_speed: {value: 1.0, unit: m/s, source: "UR3 CB3 technical specifications, typical tool speed 1 m/s (not a bound: joint speeds allow more)"}
      stop_time: {value: 1.0, unit: s, default: true, source: "cara default, worst case: replace with measured stop data (ISO 10218-1 Annex B)"}
      stop_distance: {value: 1.0, unit: m, default: true, source: "cara default, worst case: replace with measured stop data (ISO 10218-1 Annex B)"}
  ur5:
    title: Universal Robots UR5 (CB3 kinematics)
    description: {kind: urdf, file: ur_description/urdf/ur5_robot.urdf}
    flange: tool0
    # How cara.envs drives it in MuJoCo: the joints its IK moves (every joint of the model),
    # the end-effector body (the TCP without a tool), the start pose (tool down, elbow up; rad).
    sim:
      arm_joints: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint,
                   wrist_2_joint, wrist_3_joint]
      ee: tool0
      home: [0.0, -1.9, 1.9, -1.5708, -1.5708, 0.0]
    figures:
      reach: {value: 0.850, unit: m, source: "UR5 CB3 technical specifications (reach 850 mm)"}
      payload: {value: 5.0, unit: kg, source: "UR5 CB3 technical specifications"}
      max_tcp_speed: {value: 1.0, unit: m/s, source: "UR5 CB3 technical specifications, typical tool speed 1 m/s (not a bound: joint speeds allow more)"}
      stop_time: {value: 1.0, unit: s, default: true, source: "cara default, worst case: replace with measured stop data (ISO 10218-1 Annex B)"}
      stop_distance: {value: 1.0, unit: m, default: true, source: "cara default, worst case: replace with measured stop data (ISO 10218-1 Annex B)"}
  ur10:
    title: Universal Robots UR10 (CB3 kinematics)
    description: {kind: urdf, file: ur_description/urdf/ur10_robot.urdf}
    flange: tool0
    # How cara.envs drives it in MuJoCo: the joints its IK moves (every joint of the model),
    # the end-effector body (the TCP without a tool), the start pose (tool down, elbow up; rad).
    sim:
      arm_joints: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint,
                   wrist_2_joint, wrist_3_joint]
      ee: tool0
      home: [0.0, -1.9, 1.9, -1.5708, -1.5708, 0.0]
    figures:
      reach: {value: 1.300, unit: m, source: "UR10 CB3 technical specifications (reach 1300 mm)"}
      payload: {value: 10.0, unit: kg, source: "UR10 CB3 technical specifications"}
      max_tcp_speed: {value: 1.0, unit: m/s, source: "UR10 CB3 technical specifications, typical tool speed 1 m/s (not a bound: joint speeds allow more)"}
      stop_time: {value: 1.0, unit: s, default: true, source: "cara default, worst case: replace with measured stop data (ISO 10218-1 Annex B)"}
      stop_distance: {value: 1.5, unit: m, default: true, source: "cara default, worst case: replace with measured stop data (ISO 10218-1 Annex B)"}
  panda:
    title: Franka Emika Panda (arm; fingers fixed open)
    description: {kind: urdf, file: panda_description/urdf/panda.urdf}
    flange: panda_link8
    # Fingers locked fully open (0.04 m each, the widest geometry) for the assessment and, the
    # same number, held there in the simulation (cara.robots.sim.builtin_sim_robot).
    locked_joints: {panda_finger_joint1: 0.04, panda_finger_joint2: 0.04}
    # cara.envs: the seven arm joints, TCP body, start pose (rad).
    sim:
      arm_joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5,
                   panda_joint6, panda_joint7]
      ee: panda_hand_tcp
      home: [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]
    figures:
      reach: {value: 0.855, unit: m, source: "Franka Emika Panda datasheet (reach 855 mm)"}
      payload: {value: 3.0, unit: kg, source: "Franka Emika Panda datasheet"}
      max_tcp_speed: {value: 1.7, unit: m/s, source: "Franka Control Interface documentation, Cartesian translation velocity limit 1.7 m/s"}
      stop_time: {value: 1.0, unit: s, default: true, source: "cara default, worst case: replace with measured stop data (ISO 10218-1 Annex B)"}
      stop_distance: {value: 1.0, unit: m, default: true, source: "cara default, worst case: replace with measured stop data (ISO 10218-1 Annex B)"}
  fetch:
    title: Fetch mobile manipulator, arm only (gymnasium-robotics MJCF)
    description: {kind: mjcf, file: fetch/robot.xml}
    flange: gripper_link
    # The Fetch gripper points along the gripper_link x axis; the layout tool's z axis is
    # turned onto it.
    flange_rpy: [0.0, 90.0, 0.0]
    # Base slides removed (base fixed at the layout base); head and fingers fixed. The torso
    # lift stays a (prismatic) joint: the assessment must cover the raised torso.
    locked_joints: {head_pan_joint: 0.0, head_tilt_joint: 0.0,
                    r_gripper_finger_joint: 0.05, l_gripper_finger_joint: 0.05}
    # cara.envs simulates gymnasium-robotics' FetchReach scene (its names carry the prefix
    # `robot0:`), not the arm file above: the IK moves the seven arm joints, the base slides
    # and the torso are held (FetchReach's initial placement), the scene's own floor, table
    # and mocap are removed; the TCP is the site robot0:grip. Home: gripper pointing down
    # above the FetchReach table (found by the env's IK from the zero pose towards
    # (1.34, 0.75, 0.60), gripper x axis along -z).
    sim:
      kind: mjcf
      file: fetch/reach.xml
      prefix: "robot0:"
      arm_joints: ["robot0:shoulder_pan_joint", "robot0:shoulder_lift_joint",
                   "robot0:upperarm_roll_joint", "robot0:elbow_flex_joint",
                   "robot0:forearm_roll_joint", "robot0:wrist_flex_joint",
                   "robot0:wrist_roll_joint"]
      ee: "robot0:grip"
      ee_site: true
      home: [0.0106, -0.875, -0.0019, 1.4317, 0.0015, 1.014, 0.0083]
      held: {"robot0:slide0": 0.4049, "robot0:slide1": 0.48, "robot0:slide2": 0.0,
             "robot0:torso_lift_joint": 0.0386}
      remove_bodies: [floor0, table0, "robot0:mocap"]
    notes:
      - "torso lift kept as a prismatic joint over its whole MJCF range, so the reach covers every torso height (the gymnasium-robotics Fetch envs leave it at 0 m)"
      - "base fixed: the three base slide joints of the env model are removed"
      - "gripper fingers fixed fully open (0.05 m each), the widest geometry"
    figures:
      reach: {value: 1.10, unit: m, default: true, source: "cara default, from the model: shoulder-to-grip distance rounded up; no public datasheet figure checked"}
      payload: {value: 6.0, unit: kg, default: true, source: "cara default, worst case (Fetch Robotics quotes about 6 kg; not re-checked)"}
      max_tcp_speed: {value: 1.5, unit: m/s, default: true, source: "cara default, worst case: replace with the programmed limit"}
      stop_time: {value: 1.0, unit: s, default: true, source: "cara default, worst case: replace with measured stop data (ISO 10218-1 Annex B)"}
      stop_distance: {value: 1.0, unit: m, default: true, source: "cara default, worst case: replace with measured stop data (ISO 10218-1 Annex B)"}
