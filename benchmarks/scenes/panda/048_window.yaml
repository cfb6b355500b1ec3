# navigation suite: panda, family 'window', seed 5025 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 47 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[3] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 160 mm; OMPL RRTConnect + IK goal: clear, 8.37 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.20742, -0.63479, 0.02713, -1.92245, 0.10268, 1.61867, 0.71679]
target: {position: [0.6255, 0.238, 0.4169]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.0294, 0.4515, 1.1], position: [0.679, -0.2423, 0.45], rpy: [0.0, 0.0, 0.3751]}
  - {type: box, size: [0.0294, 0.4868, 1.1], position: [0.338, 0.6238, 0.45], rpy: [0.0, 0.0, 0.3751]}
  - {type: box, size: [0.0294, 0.4617, 0.3775], position: [0.5117, 0.1826, 0.0888], rpy: [0.0, 0.0, 0.3751]}
  - {type: box, size: [0.0294, 0.4617, 0.4317], position: [0.5117, 0.1826, 0.7841], rpy: [0.0, 0.0, 0.3751]}
