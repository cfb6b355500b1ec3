# navigation suite: ur5, family 'sphere', seed 6012 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 46 cm from the target; the straight joint motion to an IK goal collides (wrist_3_link - obstacles[0] (sphere))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 109 mm; OMPL RRTConnect + IK goal: clear, 1.90 s
robot: ../../../robots/ur5.yaml
map: ../../../maps/ur5.npz
start: [-0.65405, -1.36341, 1.78704, -1.4004, -1.66247, -0.12467]
target: {position: [0.4253, 0.2469, 0.2203]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: sphere, radius: 0.1055, position: [0.4443, 0.058, 0.243]}
  - {type: sphere, radius: 0.0667, position: [0.677, 0.0754, 0.2224]}
