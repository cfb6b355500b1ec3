# navigation suite: panda, family 'bin', seed 4001 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 38 cm from the target; the straight joint motion to an IK goal collides (panda_hand - obstacles[5] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 353 mm; OMPL RRTConnect + IK goal: clear, 2.50 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.16169, 0.52679, -0.0645, -1.94629, 0.13858, 2.17066, 0.76446]
target: {position: [0.4792, -0.3045, 0.2283]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.6067, 0.6204, 0.04], position: [0.4553, -0.2878, 0.0404], rpy: [0.0, 0.0, -0.4336]}
  - {type: box, size: [0.3287, 0.3423, 0.011], position: [0.4553, -0.2878, 0.0659], rpy: [0.0, 0.0, -0.4336]}
  - {type: box, size: [0.011, 0.3423, 0.1819], position: [0.3111, -0.221, 0.1614], rpy: [0.0, 0.0, -0.4336]}
  - {type: box, size: [0.011, 0.3423, 0.1819], position: [0.5994, -0.3545, 0.1614], rpy: [0.0, 0.0, -0.4336]}
  - {type: box, size: [0.3067, 0.011, 0.1819], position: [0.3857, -0.4381, 0.1614], rpy: [0.0, 0.0, -0.4336]}
  - {type: box, size: [0.3067, 0.011, 0.1819], position: [0.5249, -0.1374, 0.1614], rpy: [0.0, 0.0, -0.4336]}
