# navigation suite: panda, family 'bin', seed 4008 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 38 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[5] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_link6 - obstacles[5] (box)); OMPL RRTConnect + IK goal: clear, 2.91 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.23788, 0.95639, 0.43218, -1.40659, -0.04433, 2.45448, 0.78023]
target: {position: [0.59, 0.0258, 0.1532]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.6751, 0.7382, 0.04], position: [0.5457, -0.0356, -0.018], rpy: [0.0, 0.0, -0.1736]}
  - {type: box, size: [0.4131, 0.4762, 0.019], position: [0.5457, -0.0356, 0.0115], rpy: [0.0, 0.0, -0.1736]}
  - {type: box, size: [0.019, 0.4762, 0.2418], position: [0.3517, -0.0015, 0.1329], rpy: [0.0, 0.0, -0.1736]}
  - {type: box, size: [0.019, 0.4762, 0.2418], position: [0.7398, -0.0696, 0.1329], rpy: [0.0, 0.0, -0.1736]}
  - {type: box, size: [0.3751, 0.019, 0.2418], position: [0.5063, -0.2607, 0.1329], rpy: [0.0, 0.0, -0.1736]}
  - {type: box, size: [0.3751, 0.019, 0.2418], position: [0.5852, 0.1896, 0.1329], rpy: [0.0, 0.0, -0.1736]}
