# navigation suite: ur5, family 'sphere', seed 6015 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 42 cm from the target; the straight joint motion to an IK goal collides (wrist_2_link - obstacles[0] (sphere))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 101 mm; OMPL RRTConnect + IK goal: clear, 3.70 s
robot: ../../../robots/ur5.yaml
map: ../../../maps/ur5.npz
start: [-0.25073, -1.42179, 1.70303, -1.57765, -1.66186, 0.01944]
target: {position: [0.2569, 0.2606, 0.1305]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: sphere, radius: 0.1029, position: [0.4081, 0.1298, 0.2039]}
