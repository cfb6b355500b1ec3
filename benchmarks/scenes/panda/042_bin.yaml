# navigation suite: panda, family 'bin', seed 4007 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 49 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[5] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_hand - obstacles[3] (box)); OMPL RRTConnect + IK goal: clear, 5.40 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.47296, 1.27645, 0.52102, -0.90485, 0.00643, 2.64493, 0.67474]
target: {position: [0.6103, 0.0618, 0.1574]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.6139, 0.6504, 0.04], position: [0.5822, 0.1313, 0.001], rpy: [0.0, 0.0, -0.0619]}
  - {type: box, size: [0.3422, 0.3787, 0.0141], position: [0.5822, 0.1313, 0.0281], rpy: [0.0, 0.0, -0.0619]}
  - {type: box, size: [0.0141, 0.3787, 0.2134], position: [0.4185, 0.1415, 0.1377], rpy: [0.0, 0.0, -0.0619]}
  - {type: box, size: [0.0141, 0.3787, 0.2134], position: [0.7459, 0.1212, 0.1377], rpy: [0.0, 0.0, -0.0619]}
  - {type: box, size: [0.3139, 0.0141, 0.2134], position: [0.5709, -0.0506, 0.1377], rpy: [0.0, 0.0, -0.0619]}
  - {type: box, size: [0.3139, 0.0141, 0.2134], position: [0.5935, 0.3133, 0.1377], rpy: [0.0, 0.0, -0.0619]}
