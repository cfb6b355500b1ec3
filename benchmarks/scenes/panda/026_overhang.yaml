# navigation suite: panda, family 'overhang', seed 2008 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 43 cm from the target; the straight joint motion to an IK goal collides (panda_leftfinger - obstacles[0] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_leftfinger - obstacles[0] (box)); OMPL RRTConnect + IK goal: clear, 3.93 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.1035, 0.23306, 0.16738, -1.67385, -0.02213, 2.0479, 0.88357]
target: {position: [0.5094, 0.3628, 0.1226]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.4413, 0.5249, 0.0277], position: [0.5498, 0.399, 0.2492], rpy: [0.0, 0.0, 0.3952]}
  - {type: cylinder, radius: 0.025, length: 0.3353, position: [0.8152, 0.2578, 0.0677], rpy: [0.0, 0.0, 0.3952]}
  - {type: cylinder, radius: 0.025, length: 0.3353, position: [0.6362, 0.6869, 0.0677], rpy: [0.0, 0.0, 0.3952]}
