# navigation suite: panda, family 'window', seed 5011 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 53 cm from the target; the straight joint motion to an IK goal collides (panda_hand - obstacles[3] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 169 mm; OMPL RRTConnect + IK goal: clear, 8.43 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.05339, -0.6344, -0.02399, -1.76656, 0.0435, 1.78112, 0.79642]
target: {position: [0.6506, -0.0717, 0.4326]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.025, 0.44, 1.1], position: [0.5248, -0.459, 0.45], rpy: [0.0, 0.0, 0.0407]}
  - {type: box, size: [0.025, 0.5708, 1.1], position: [0.4885, 0.4348, 0.45], rpy: [0.0, 0.0, 0.0407]}
  - {type: box, size: [0.025, 0.3892, 0.3031], position: [0.508, -0.0448, 0.0516], rpy: [0.0, 0.0, 0.0407]}
  - {type: box, size: [0.025, 0.3892, 0.4174], position: [0.508, -0.0448, 0.7913], rpy: [0.0, 0.0, 0.0407]}
