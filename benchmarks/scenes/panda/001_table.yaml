# navigation suite: panda, family 'table', seed 6 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 55 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[9] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 424 mm; OMPL RRTConnect + IK goal: clear, 9.43 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.38605, 0.27675, 0.57868, -2.10394, 0.38044, 1.97493, 0.89539]
target: {position: [0.5575, -0.0298, 0.2526]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.4562, 0.9469, 0.03], position: [0.5277, 0.0201, 0.0904], rpy: [0.0, 0.0, 0.0382]}
  - {type: box, size: [0.04, 0.04, 0.3754], position: [0.3466, -0.4305, -0.1123], rpy: [0.0, 0.0, 0.0382]}
  - {type: box, size: [0.04, 0.04, 0.3754], position: [0.3128, 0.4557, -0.1123], rpy: [0.0, 0.0, 0.0382]}
  - {type: box, size: [0.04, 0.04, 0.3754], position: [0.7425, -0.4154, -0.1123], rpy: [0.0, 0.0, 0.0382]}
  - {type: box, size: [0.04, 0.04, 0.3754], position: [0.7087, 0.4708, -0.1123], rpy: [0.0, 0.0, 0.0382]}
  - {type: cylinder, radius: 0.0281, length: 0.1829, position: [0.5623, -0.1567, 0.1968], rpy: [0.0, 0.0, 0.0382]}
  - {type: cylinder, radius: 0.0252, length: 0.2849, position: [0.5528, 0.0944, 0.2478], rpy: [0.0, 0.0, 0.0382]}
  - {type: box, size: [0.063, 0.0848, 0.1941], position: [0.4172, 0.2209, 0.2024], rpy: [0.0, 0.0, 0.2976]}
  - {type: box, size: [0.0808, 0.0911, 0.2299], position: [0.5535, -0.3042, 0.2203], rpy: [0.0, 0.0, -0.1427]}
  - {type: cylinder, radius: 0.0493, length: 0.1681, position: [0.4879, 0.3388, 0.1894], rpy: [0.0, 0.0, 0.0382]}
