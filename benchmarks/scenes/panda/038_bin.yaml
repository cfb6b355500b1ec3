# navigation suite: panda, family 'bin', seed 4003 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 47 cm from the target; the straight joint motion to an IK goal collides (panda_hand - obstacles[5] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_hand - obstacles[5] (box)); OMPL RRTConnect + IK goal: clear, 2.48 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.08865, 0.33381, 0.03625, -2.11324, 0.00068, 2.06698, 0.64044]
target: {position: [0.4261, -0.3963, 0.2034]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.6638, 0.7087, 0.04], position: [0.3875, -0.3176, 0.0274], rpy: [0.0, 0.0, -0.3974]}
  - {type: box, size: [0.393, 0.4379, 0.0146], position: [0.3875, -0.3176, 0.0547], rpy: [0.0, 0.0, -0.3974]}
  - {type: box, size: [0.0146, 0.4379, 0.2445], position: [0.2131, -0.2444, 0.1797], rpy: [0.0, 0.0, -0.3974]}
  - {type: box, size: [0.0146, 0.4379, 0.2445], position: [0.562, -0.3908, 0.1797], rpy: [0.0, 0.0, -0.3974]}
  - {type: box, size: [0.3638, 0.0146, 0.2445], position: [0.3056, -0.5128, 0.1797], rpy: [0.0, 0.0, -0.3974]}
  - {type: box, size: [0.3638, 0.0146, 0.2445], position: [0.4694, -0.1224, 0.1797], rpy: [0.0, 0.0, -0.3974]}
