# navigation suite: xarm7, family 'pillars', seed 1005 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 65 cm from the target; the straight joint motion to an IK goal collides (link5 - obstacles[0] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 463 mm; OMPL RRTConnect + IK goal: clear, 6.08 s
robot: ../../../robots/xarm7.yaml
map: ../../../maps/xarm7.npz
start: [0.21811, -0.08468, 0.10101, 1.11652, -0.06432, 1.22849, -0.00642]
target: {position: [0.239, -0.4854, 0.451]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: cylinder, radius: 0.0428, length: 0.9054, position: [0.3231, -0.0887, 0.3842], rpy: [0.0, 0.0, -0.4178]}
  - {type: cylinder, radius: 0.0392, length: 0.9054, position: [0.3772, -0.1305, 0.3842], rpy: [0.0, 0.0, -0.4178]}
  - {type: cylinder, radius: 0.0224, length: 0.9054, position: [0.2871, -0.2331, 0.3842], rpy: [0.0, 0.0, -0.4178]}
  - {type: cylinder, radius: 0.0231, length: 0.9054, position: [0.2644, -0.2912, 0.3842], rpy: [0.0, 0.0, -0.4178]}
