# navigation suite: panda, family 'window', seed 5057 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 53 cm from the target; the straight joint motion to an IK goal collides (panda_leftfinger - obstacles[3] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 178 mm; OMPL RRTConnect + IK goal: clear, 4.01 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.06102, -0.57432, -0.20309, -1.61283, 0.1168, 1.9315, 0.72378]
target: {position: [0.6111, -0.221, 0.4763]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.0291, 0.5381, 1.1], position: [0.2303, -0.616, 0.45], rpy: [0.0, 0.0, -0.4984]}
  - {type: box, size: [0.0291, 0.4336, 1.1], position: [0.6673, 0.187, 0.45], rpy: [0.0, 0.0, -0.4984]}
  - {type: box, size: [0.0291, 0.4284, 0.422], position: [0.4613, -0.1915, 0.111], rpy: [0.0, 0.0, -0.4984]}
  - {type: box, size: [0.0291, 0.4284, 0.3677], position: [0.4613, -0.1915, 0.8162], rpy: [0.0, 0.0, -0.4984]}
