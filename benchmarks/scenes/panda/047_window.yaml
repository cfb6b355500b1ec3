# navigation suite: panda, family 'window', seed 5023 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 52 cm from the target; the straight joint motion to an IK goal collides (panda_hand - obstacles[0] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 140 mm; OMPL RRTConnect + IK goal: clear, 4.89 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.05301, -0.70742, 0.13028, -1.82329, 0.08461, 1.75654, 0.68597]
target: {position: [0.5961, 0.2474, 0.4483]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.0204, 0.4622, 1.1], position: [0.6479, -0.2225, 0.45], rpy: [0.0, 0.0, 0.423]}
  - {type: box, size: [0.0204, 0.5068, 1.1], position: [0.2721, 0.6123, 0.45], rpy: [0.0, 0.0, 0.423]}
  - {type: box, size: [0.0204, 0.431, 0.349], position: [0.4646, 0.1847, 0.0745], rpy: [0.0, 0.0, 0.423]}
  - {type: box, size: [0.0204, 0.431, 0.4065], position: [0.4646, 0.1847, 0.7967], rpy: [0.0, 0.0, 0.423]}
