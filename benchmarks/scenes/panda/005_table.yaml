# navigation suite: panda, family 'table', seed 10 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 57 cm from the target; the straight joint motion to an IK goal collides (panda_link5 - obstacles[7] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_link7 - obstacles[5] (box)); OMPL RRTConnect + IK goal: clear, 2.85 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.16234, 0.2383, -0.2198, -1.92336, -0.16473, 1.98778, 0.89637]
target: {position: [0.4391, 0.3295, 0.3113]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.4224, 0.8282, 0.03], position: [0.4571, 0.2242, 0.1593], rpy: [0.0, 0.0, 0.456]}
  - {type: box, size: [0.04, 0.04, 0.4443], position: [0.4635, -0.2005, -0.0779], rpy: [0.0, 0.0, 0.456]}
  - {type: box, size: [0.04, 0.04, 0.4443], position: [0.1252, 0.4892, -0.0779], rpy: [0.0, 0.0, 0.456]}
  - {type: box, size: [0.04, 0.04, 0.4443], position: [0.7889, -0.0409, -0.0779], rpy: [0.0, 0.0, 0.456]}
  - {type: box, size: [0.04, 0.04, 0.4443], position: [0.4506, 0.6488, -0.0779], rpy: [0.0, 0.0, 0.456]}
  - {type: box, size: [0.1203, 0.0978, 0.2578], position: [0.5004, 0.2115, 0.3032], rpy: [0.0, 0.0, 0.6523]}
  - {type: cylinder, radius: 0.0483, length: 0.183, position: [0.3808, 0.4484, 0.2658], rpy: [0.0, 0.0, 0.456]}
  - {type: cylinder, radius: 0.0331, length: 0.2455, position: [0.4985, 0.0199, 0.297], rpy: [0.0, 0.0, 0.456]}
