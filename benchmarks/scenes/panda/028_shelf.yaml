# navigation suite: panda, family 'shelf', seed 3007 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 46 cm from the target; the straight joint motion to an IK goal collides (panda_hand - obstacles[3] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 242 mm; OMPL RRTConnect + IK goal: clear, 5.18 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.15914, -0.31569, -0.13241, -2.3972, -0.06389, 1.88129, 0.82659]
target: {position: [0.7192, -0.1554, 0.7571]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3743, 0.7973, 0.02], position: [0.7795, -0.0676, 0.0086], rpy: [0.0, 0.0, -0.0539]}
  - {type: box, size: [0.3743, 0.7973, 0.02], position: [0.7795, -0.0676, 0.3258], rpy: [0.0, 0.0, -0.0539]}
  - {type: box, size: [0.3743, 0.7973, 0.02], position: [0.7795, -0.0676, 0.643], rpy: [0.0, 0.0, -0.0539]}
  - {type: box, size: [0.3743, 0.7973, 0.02], position: [0.7795, -0.0676, 0.9601], rpy: [0.0, 0.0, -0.0539]}
  - {type: box, size: [0.02, 0.7973, 0.9715], position: [0.9564, -0.0772, 0.4844], rpy: [0.0, 0.0, -0.0539]}
  - {type: box, size: [0.3743, 0.02, 0.9715], position: [0.7586, -0.4557, 0.4844], rpy: [0.0, 0.0, -0.0539]}
  - {type: box, size: [0.3743, 0.02, 0.9715], position: [0.8005, 0.3205, 0.4844], rpy: [0.0, 0.0, -0.0539]}
