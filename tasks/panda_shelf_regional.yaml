# The same scene planned with the obstacle field SAMPLED ON THE MAP (eq. 4: computed once per
# scene and map, then a lookup per step), on a regional map of the postures this task needs.
# Make the map first: cortical train tasks/panda_shelf_regional.yaml --region  (about 20 s)
# Panda: from the ready posture into a shelf compartment (open towards the robot).
# Without the obstacle field link 6 hits the shelf's top board on the way in.
robot: ../robots/panda.yaml
map: ../maps/panda_shelf_region.npz   # a regional map: cortical train tasks/panda_shelf_regional.yaml --region
start: ready
target: {position: [0.65, 0.0, 0.42]}             # inside, between the boards
duration: 3.0
dt: 0.01
virtual_target: straight   # this file shows the sampled field of the paper, not the navigation
fields:
  target: {weight: 1.0}
  obstacles: {weight: 0.3, margin: 0.05, evaluate: map}
obstacles:   # boxes: size = full edge lengths [m]
  - {type: box, size: [0.3, 0.6, 0.02], position: [0.7, 0.0, 0.25]}     # bottom board
  - {type: box, size: [0.3, 0.6, 0.02], position: [0.7, 0.0, 0.62]}     # top board
  - {type: box, size: [0.02, 0.6, 0.4], position: [0.86, 0.0, 0.435]}   # back wall
  - {type: box, size: [0.3, 0.02, 0.4], position: [0.7, 0.31, 0.435]}   # left side
  - {type: box, size: [0.3, 0.02, 0.4], position: [0.7, -0.31, 0.435]}  # right side
