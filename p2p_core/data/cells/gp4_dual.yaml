# Two GP4-like arms facing each other across one 48 x 48 stud baseplate.
# Facts: the project's reference/workcell.md; modelling choices: docs/workcell.md. Shipped with
# p2p as package data (p2p_core/data/cells/): a run names another cell in its `workcell:` section.
# World frame: robot r1's mounting point, x towards r2, z up. Lengths in metres.
name: gp4_dual
description: two GP4-like arms, 0.88 m apart, one 48x48 plate for building and supply
plate:
  size_studs: [48, 48]
  center_m: [0.409, 0.0, 0.19]     # centre of the plate's top surface
  yaw_rad: 0.0
  thickness_m: 0.0032
  stud_pitch_m: 0.008
  brick_height_m: 0.0096
table:
  center_m: [0.44, 0.0, 0.1868]    # top surface, under the plate
  size_m: [0.6985, 1.219]
# Plate studs [x0, x1) x [y0, y1) where designs are built; a design is centred on it. Its
# centre (stud 28, world x 0.441) is the midpoint between the arms: the plate itself sits
# nearer r1 (its centre is 0.409 m from r1, 0.471 m from r2), so centring a tall design on the
# plate would put its top out of r2's reach.
build_area:
  x_studs: [16, 40]
  y_studs: [8, 40]
  max_layers: 20
robots:
  - name: r1
    urdf: urdf/gp4.urdf
    base_link: base_link
    tip_link: tcp
    base_xyz_m: [0.0, 0.0, 0.0]
    base_yaw_rad: 0.0
    home_q_deg: [0.0, -15.46, -40.36, 0.0, -65.10, 0.0]   # flange at (0.2, 0, 0.4) m
    supply_edge: x_min
    # Tool centre point beyond the flange: 0.183 m per the brief (as the URDF is written);
    # APEX-MR's IK uses 0.111 m. One number per arm: it moves the tcp link and stretches the
    # tool's collision box (docs/workcell.md, "Tool length").
    tcp_beyond_flange_m: 0.183
  - name: r2
    urdf: urdf/gp4.urdf
    base_link: base_link
    tip_link: tcp
    base_xyz_m: [0.88, 0.0, 0.0]
    base_yaw_rad: 3.141592653589793
    home_q_deg: [0.0, -15.46, -40.36, 0.0, -65.10, 0.0]
    supply_edge: x_max
    tcp_beyond_flange_m: 0.183
handover:
  point_m: [0.44, -0.16, 0.33]     # the brick's bottom centre during a tool-to-tool handover
relay:                             # where one arm sets a brick down for the other
  x_stud: 24
  y_stud: 1
  long_axis: x
skills:
  approach_m: 0.02
  above_m: 0.008
  twist_deg: 16.0
  twist_lift_m: 0.015
  clearance_m: 0.002
  max_joint_jump_rad: 1.0
supply:
  mode: auto                         # single bricks when they fit, else restocked stations
  single_max_steps: 40               # auto: stations for longer sequences (MILP speed)
  restock_s: 5.0                     # operator time to refill a station after a pick
  restock_cost_rad: 0.0
  band_depth_studs: 8                # columns of bricks along each arm's edge (x 0-7, 40-47)
  gap_studs: 1
  spares_per_type: 1                 # per part and arm: fewer relays when the split is uneven
