# navigation suite: xarm7, family 'shelf', seed 3017 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 44 cm from the target; the straight joint motion to an IK goal collides (link7 - obstacles[1] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 243 mm; OMPL RRTConnect + IK goal: clear, 7.23 s
robot: ../../../robots/xarm7.yaml
map: ../../../maps/xarm7.npz
start: [-0.01053, -0.42954, 0.16392, 1.2723, -0.07909, 1.00656, -0.10276]
target: {position: [0.6609, -0.0496, 0.3424]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.2963, 0.5854, 0.0175], position: [0.6624, -0.0233, 0.2327], rpy: [0.0, 0.0, -0.1572]}
  - {type: box, size: [0.2963, 0.5854, 0.0175], position: [0.6624, -0.0233, 0.5036], rpy: [0.0, 0.0, -0.1572]}
  - {type: box, size: [0.2963, 0.5854, 0.0175], position: [0.6624, -0.0233, 0.7744], rpy: [0.0, 0.0, -0.1572]}
  - {type: box, size: [0.0175, 0.5854, 0.5592], position: [0.8001, -0.0451, 0.5036], rpy: [0.0, 0.0, -0.1572]}
  - {type: box, size: [0.2963, 0.0175, 0.5592], position: [0.6179, -0.3037, 0.5036], rpy: [0.0, 0.0, -0.1572]}
  - {type: box, size: [0.2963, 0.0175, 0.5592], position: [0.7068, 0.2571, 0.5036], rpy: [0.0, 0.0, -0.1572]}
