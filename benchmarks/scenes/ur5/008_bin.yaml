# navigation suite: ur5, family 'bin', seed 4000 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 42 cm from the target; the straight joint motion to an IK goal collides (wrist_3_link - obstacles[4] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 258 mm; OMPL RRTConnect + IK goal: clear, 3.73 s
robot: ../../../robots/ur5.yaml
map: ../../../maps/ur5.npz
start: [-1.0354, -0.95074, 1.44093, -1.75204, -1.60496, 0.1164]
target: {position: [0.5786, -0.1309, 0.0443]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.6034, 0.5713, 0.035], position: [0.5274, -0.1207, -0.0872], rpy: [0.0, 0.0, -0.0454]}
  - {type: box, size: [0.3598, 0.3278, 0.0093], position: [0.5274, -0.1207, -0.0651], rpy: [0.0, 0.0, -0.0454]}
  - {type: box, size: [0.0093, 0.3278, 0.2123], position: [0.3523, -0.1128, 0.0451], rpy: [0.0, 0.0, -0.0454]}
  - {type: box, size: [0.0093, 0.3278, 0.2123], position: [0.7025, -0.1287, 0.0451], rpy: [0.0, 0.0, -0.0454]}
  - {type: box, size: [0.3412, 0.0093, 0.2123], position: [0.5202, -0.2798, 0.0451], rpy: [0.0, 0.0, -0.0454]}
  - {type: box, size: [0.3412, 0.0093, 0.2123], position: [0.5346, 0.0383, 0.0451], rpy: [0.0, 0.0, -0.0454]}
