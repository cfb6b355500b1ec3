# navigation suite: panda, family 'window', seed 5000 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 44 cm from the target; the straight joint motion to an IK goal collides (panda_hand - obstacles[3] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 133 mm; OMPL RRTConnect + IK goal: clear, 4.70 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.03238, -0.67869, -0.07655, -1.85988, -0.16607, 1.7978, 0.83057]
target: {position: [0.5458, -0.2734, 0.5077]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.028, 0.5238, 1.1], position: [0.2716, -0.6147, 0.45], rpy: [0.0, 0.0, -0.4447]}
  - {type: box, size: [0.028, 0.5221, 1.1], position: [0.6488, 0.1771, 0.45], rpy: [0.0, 0.0, -0.4447]}
  - {type: box, size: [0.028, 0.354, 0.4433], position: [0.4604, -0.2184, 0.1216], rpy: [0.0, 0.0, -0.4447]}
  - {type: box, size: [0.028, 0.354, 0.359], position: [0.4604, -0.2184, 0.8205], rpy: [0.0, 0.0, -0.4447]}
