# navigation suite: panda, family 'table', seed 11 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 64 cm from the target; the straight joint motion to an IK goal collides (panda_hand - obstacles[7] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 515 mm; OMPL RRTConnect + IK goal: clear, 2.39 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.17769, 0.49447, 0.42632, -1.89426, 0.27153, 2.23461, 0.73719]
target: {position: [0.408, -0.2781, 0.2982]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.4043, 0.737, 0.03], position: [0.5124, -0.1996, 0.1252], rpy: [0.0, 0.0, -0.3714]}
  - {type: box, size: [0.04, 0.04, 0.4102], position: [0.2291, -0.4525, -0.0949], rpy: [0.0, 0.0, -0.3714]}
  - {type: box, size: [0.04, 0.04, 0.4102], position: [0.4748, 0.1783, -0.0949], rpy: [0.0, 0.0, -0.3714]}
  - {type: box, size: [0.04, 0.04, 0.4102], position: [0.55, -0.5775, -0.0949], rpy: [0.0, 0.0, -0.3714]}
  - {type: box, size: [0.04, 0.04, 0.4102], position: [0.7957, 0.0533, -0.0949], rpy: [0.0, 0.0, -0.3714]}
  - {type: cylinder, radius: 0.0405, length: 0.2285, position: [0.3542, -0.4164, 0.2545], rpy: [0.0, 0.0, -0.3714]}
  - {type: box, size: [0.1136, 0.0831, 0.2182], position: [0.473, -0.1431, 0.2493], rpy: [0.0, 0.0, -0.364]}
  - {type: box, size: [0.0914, 0.0665, 0.1725], position: [0.4616, 0.0277, 0.2265], rpy: [0.0, 0.0, -0.0692]}
  - {type: box, size: [0.0558, 0.1127, 0.1701], position: [0.5266, -0.4509, 0.2253], rpy: [0.0, 0.0, -0.4415]}
  - {type: cylinder, radius: 0.0304, length: 0.1303, position: [0.4579, -0.0636, 0.2054], rpy: [0.0, 0.0, -0.3714]}
