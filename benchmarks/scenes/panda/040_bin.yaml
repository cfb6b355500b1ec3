# navigation suite: panda, family 'bin', seed 4005 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 40 cm from the target; the straight joint motion to an IK goal collides (panda_hand - obstacles[4] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_hand - obstacles[4] (box)); OMPL RRTConnect + IK goal: clear, 2.07 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.06492, 0.52922, -0.29921, -2.04503, 0.09331, 2.21042, 0.89934]
target: {position: [0.5381, 0.1976, 0.1731]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.6886, 0.7496, 0.04], position: [0.4276, 0.2563, 0.0096], rpy: [0.0, 0.0, 0.4277]}
  - {type: box, size: [0.4248, 0.4857, 0.0181], position: [0.4276, 0.2563, 0.0387], rpy: [0.0, 0.0, 0.4277]}
  - {type: box, size: [0.0181, 0.4857, 0.1812], position: [0.2426, 0.172, 0.1302], rpy: [0.0, 0.0, 0.4277]}
  - {type: box, size: [0.0181, 0.4857, 0.1812], position: [0.6126, 0.3407, 0.1302], rpy: [0.0, 0.0, 0.4277]}
  - {type: box, size: [0.3886, 0.0181, 0.1812], position: [0.5246, 0.0436, 0.1302], rpy: [0.0, 0.0, 0.4277]}
  - {type: box, size: [0.3886, 0.0181, 0.1812], position: [0.3306, 0.4691, 0.1302], rpy: [0.0, 0.0, 0.4277]}
