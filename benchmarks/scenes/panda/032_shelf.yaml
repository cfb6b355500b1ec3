# navigation suite: panda, family 'shelf', seed 3015 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 57 cm from the target; the straight joint motion to an IK goal collides (panda_link7 - obstacles[1] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 214 mm; OMPL RRTConnect + IK goal: clear, 5.94 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.16121, -0.15795, -0.04039, -2.45115, 0.15242, 1.73717, 0.85081]
target: {position: [0.5359, -0.406, 0.6196]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3761, 0.7052, 0.02], position: [0.6567, -0.2791, 0.2011], rpy: [0.0, 0.0, -0.427]}
  - {type: box, size: [0.3761, 0.7052, 0.02], position: [0.6567, -0.2791, 0.4863], rpy: [0.0, 0.0, -0.427]}
  - {type: box, size: [0.3761, 0.7052, 0.02], position: [0.6567, -0.2791, 0.7716], rpy: [0.0, 0.0, -0.427]}
  - {type: box, size: [0.02, 0.7052, 0.5905], position: [0.8188, -0.3529, 0.4863], rpy: [0.0, 0.0, -0.427]}
  - {type: box, size: [0.3761, 0.02, 0.5905], position: [0.5149, -0.591, 0.4863], rpy: [0.0, 0.0, -0.427]}
  - {type: box, size: [0.3761, 0.02, 0.5905], position: [0.7986, 0.0327, 0.4863], rpy: [0.0, 0.0, -0.427]}
