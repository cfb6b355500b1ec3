# navigation suite: panda, family 'window', seed 5063 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 50 cm from the target; the straight joint motion to an IK goal collides (panda_rightfinger - obstacles[3] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 178 mm; OMPL RRTConnect + IK goal: clear, 5.72 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.16087, -0.62201, -0.0724, -1.75305, -0.04122, 1.78717, 0.87702]
target: {position: [0.562, 0.2801, 0.4929]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.0299, 0.4485, 1.1], position: [0.6451, -0.2089, 0.45], rpy: [0.0, 0.0, 0.4645]}
  - {type: box, size: [0.0299, 0.5445, 1.1], position: [0.2404, 0.5989, 0.45], rpy: [0.0, 0.0, 0.4645]}
  - {type: box, size: [0.0299, 0.4069, 0.3802], position: [0.4535, 0.1735, 0.0901], rpy: [0.0, 0.0, 0.4645]}
  - {type: box, size: [0.0299, 0.4069, 0.3718], position: [0.4535, 0.1735, 0.8141], rpy: [0.0, 0.0, 0.4645]}
