# navigation suite: panda, family 'pillars', seed 1017 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 84 cm from the target; the straight joint motion to an IK goal collides (panda_link5 - obstacles[0] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 195 mm; OMPL RRTConnect + IK goal: clear, 1.94 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.07765, 0.51365, -0.27642, -1.78459, -0.05188, 2.17622, 0.7176]
target: {position: [0.2689, 0.5463, 0.375]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: cylinder, radius: 0.0387, length: 1.061, position: [0.5207, 0.0256, 0.4805], rpy: [0.0, 0.0, 0.4184]}
  - {type: cylinder, radius: 0.0266, length: 1.061, position: [0.5045, 0.0712, 0.4805], rpy: [0.0, 0.0, 0.4184]}
  - {type: cylinder, radius: 0.0319, length: 1.061, position: [0.4349, 0.083, 0.4805], rpy: [0.0, 0.0, 0.4184]}
  - {type: cylinder, radius: 0.0387, length: 1.061, position: [0.3583, 0.3306, 0.4805], rpy: [0.0, 0.0, 0.4184]}
