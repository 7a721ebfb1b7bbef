# A test task folder in the reference format, written short: a cylinder with no point file (the
# loader samples its surface), environment parts of every kind listed out of order, and only the
# planner options without a default; the rest take ours.

cylinder_object:
  radius: 0.5
  height: 2
  contact_file: "none"
  disabled_normal_directions: [[0,0,1]] # no points on the bottom cap

maximum_surface_contact_points: 40

environment:
  cylinder_1:
    radius: 0.5
    height: 1
    location: [6,0,0.5]
  block_2:
    dimension: [1,1,1]
    location: [-6,0,0.5]
  ellipsoid_1:
    dimension: [0.5,0.5,0.25]
    location: [0,6,0.25]
  block_1:
    dimension: [20,20,1]
    location: [0,0,-0.5]

robot_object_friction_coefficient: 0.5
environment_object_friction_coefficient: 0.4
task_dynamics: "force_closure"
object_weight: [0,0,-0.3,0,0,0]
object_inertia:
  [ 1, 0, 0, 0, 0, 0,
    0, 1, 0, 0, 0, 0,
    0, 0, 1, 0, 0, 0,
    0, 0, 0, 0.1, 0, 0,
    0, 0, 0, 0, 0.1, 0,
    0, 0, 0, 0, 0, 0.1 ]

free_sphere_robot:
  number_of_contacts: 2
  radius: 0.1
  patch_contact: false

object_start_pose: [0,0,1,0,0,0,1]
object_goal_pose: [1,0,1,0,0,0,1]

rrt_options:
  goal_thr: 0.2
  sample:
    position_upper_bound: [2,1,2]
    position_lower_bound: [-1,-1,1]
