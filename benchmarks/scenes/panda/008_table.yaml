# navigation suite: panda, family 'table', seed 14 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 47 cm from the target; the straight joint motion to an IK goal collides (panda_hand - obstacles[8] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_hand - obstacles[6] (cylinder)); OMPL RRTConnect + IK goal: clear, 11.07 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.61337, 0.21331, 0.67028, -2.08127, 0.16741, 2.18451, 0.8347]
target: {position: [0.5203, 0.2474, 0.2941]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.529, 0.8603, 0.03], position: [0.5017, 0.1724, 0.1404], rpy: [0.0, 0.0, 0.331]}
  - {type: box, size: [0.04, 0.04, 0.4254], position: [0.41, -0.2822, -0.0873], rpy: [0.0, 0.0, 0.331]}
  - {type: box, size: [0.04, 0.04, 0.4254], position: [0.1499, 0.4746, -0.0873], rpy: [0.0, 0.0, 0.331]}
  - {type: box, size: [0.04, 0.04, 0.4254], position: [0.8536, -0.1298, -0.0873], rpy: [0.0, 0.0, 0.331]}
  - {type: box, size: [0.04, 0.04, 0.4254], position: [0.5935, 0.6271, -0.0873], rpy: [0.0, 0.0, 0.331]}
  - {type: box, size: [0.1189, 0.0786, 0.2508], position: [0.57, 0.1209, 0.2808], rpy: [0.0, 0.0, 0.2702]}
  - {type: cylinder, radius: 0.0377, length: 0.1938, position: [0.4768, 0.3743, 0.2523], rpy: [0.0, 0.0, 0.331]}
  - {type: cylinder, radius: 0.0258, length: 0.1632, position: [0.3459, 0.3932, 0.237], rpy: [0.0, 0.0, 0.331]}
  - {type: box, size: [0.1148, 0.1027, 0.1237], position: [0.2785, 0.3864, 0.2173], rpy: [0.0, 0.0, 0.8084]}
  - {type: cylinder, radius: 0.0291, length: 0.1517, position: [0.5005, 0.503, 0.2312], rpy: [0.0, 0.0, 0.331]}
