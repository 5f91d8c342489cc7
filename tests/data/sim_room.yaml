# A 10 x 4 m room (inner faces at x = 0.1..9.9, y = 0.1..3.9) with a wall across
# x = 5 that has a 1 m door at y = 1.5..2.5: two rooms for earshot and sound tests.
name: sim_room
walls:
  - {points: [[0, 0], [10, 0], [10, 4], [0, 4], [0, 0]], thickness: 0.2}
  - {points: [[5, 0], [5, 1.5]], thickness: 0.2}
  - {points: [[5, 2.5], [5, 4]], thickness: 0.2}
places:
  home: [1, 2, 0]
  west: [2, 1]
  east: [8, 1]
  east_far: [9, 3]
  door: [5, 2]
