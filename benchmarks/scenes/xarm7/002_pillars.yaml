# navigation suite: xarm7, family 'pillars', seed 1004 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 60 cm from the target; the straight joint motion to an IK goal collides (link6 - obstacles[0] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 504 mm; OMPL RRTConnect + IK goal: clear, 5.26 s
robot: ../../../robots/xarm7.yaml
map: ../../../maps/xarm7.npz
start: [-0.47358, -0.12951, -0.68215, 0.94428, -0.2266, 1.12069, -0.12375]
target: {position: [0.5267, 0.0691, 0.4143]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: cylinder, radius: 0.0327, length: 0.9008, position: [0.2871, -0.2047, 0.3819], rpy: [0.0, 0.0, -0.4991]}
  - {type: cylinder, radius: 0.039, length: 0.9008, position: [0.3926, -0.0761, 0.3819], rpy: [0.0, 0.0, -0.4991]}
