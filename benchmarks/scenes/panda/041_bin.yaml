# navigation suite: panda, family 'bin', seed 4006 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 55 cm from the target; the straight joint motion to an IK goal collides (panda_hand - obstacles[5] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_link7 - obstacles[5] (box)); OMPL RRTConnect + IK goal: clear, 3.80 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.32857, 0.70894, 0.42358, -1.72691, 0.18621, 2.2108, 0.92361]
target: {position: [0.5835, -0.1109, 0.1693]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.6308, 0.7706, 0.04], position: [0.5499, -0.056, 0.0074], rpy: [0.0, 0.0, -0.0457]}
  - {type: box, size: [0.3516, 0.4914, 0.0104], position: [0.5499, -0.056, 0.0326], rpy: [0.0, 0.0, -0.0457]}
  - {type: box, size: [0.0104, 0.4914, 0.1939], position: [0.3795, -0.0482, 0.1344], rpy: [0.0, 0.0, -0.0457]}
  - {type: box, size: [0.0104, 0.4914, 0.1939], position: [0.7203, -0.0637, 0.1344], rpy: [0.0, 0.0, -0.0457]}
  - {type: box, size: [0.3308, 0.0104, 0.1939], position: [0.5389, -0.2962, 0.1344], rpy: [0.0, 0.0, -0.0457]}
  - {type: box, size: [0.3308, 0.0104, 0.1939], position: [0.5609, 0.1843, 0.1344], rpy: [0.0, 0.0, -0.0457]}
