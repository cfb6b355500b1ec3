# navigation suite: panda, family 'pillars', seed 1010 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 89 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[0] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_link7 - obstacles[0] (cylinder)); OMPL RRTConnect + IK goal: clear, 2.45 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.32085, 0.10498, 0.06608, -1.79759, 0.02826, 2.09322, 0.66984]
target: {position: [0.2753, -0.6046, 0.4738]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: cylinder, radius: 0.0423, length: 1.0747, position: [0.4736, -0.0449, 0.4874], rpy: [0.0, 0.0, -0.405]}
  - {type: cylinder, radius: 0.0267, length: 1.0747, position: [0.4942, -0.0854, 0.4874], rpy: [0.0, 0.0, -0.405]}
  - {type: cylinder, radius: 0.0493, length: 1.0747, position: [0.4289, -0.2679, 0.4874], rpy: [0.0, 0.0, -0.405]}
