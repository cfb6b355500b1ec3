dt: 0.01
duration: 3.0
map: ../maps/planar3.npz
obstacles:
- position:
  - 0.6
  - 2.1
  - 0.0
  size:
  - 0.1
  - 1.2
  - 0.3
  type: box
robot: ../robots/planar3.yaml
start: home
target:
  position:
  - -0.3
  - 1.9
  - 0.0
virtual_target: navigation
