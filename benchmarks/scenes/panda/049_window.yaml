# navigation suite: panda, family 'window', seed 5030 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 49 cm from the target; the straight joint motion to an IK goal collides (panda_link7 - obstacles[3] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 123 mm; OMPL RRTConnect + IK goal: clear, 8.40 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.01926, -0.82961, -0.04842, -2.04214, 0.04572, 1.863, 0.71806]
target: {position: [0.5676, -0.0885, 0.393]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.0275, 0.4812, 1.1], position: [0.3666, -0.5493, 0.45], rpy: [0.0, 0.0, -0.2129]}
  - {type: box, size: [0.0275, 0.4144, 1.1], position: [0.5678, 0.3814, 0.45], rpy: [0.0, 0.0, -0.2129]}
  - {type: box, size: [0.0275, 0.5044, 0.3323], position: [0.4707, -0.0676, 0.0661], rpy: [0.0, 0.0, -0.2129]}
  - {type: box, size: [0.0275, 0.5044, 0.4454], position: [0.4707, -0.0676, 0.7773], rpy: [0.0, 0.0, -0.2129]}
