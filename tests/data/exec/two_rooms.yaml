# Two 6 x 6 m rooms joined by a 1 m door in the wall at x = 6.
name: two_rooms
units: m
walls:
  - {points: [[0, 0], [12, 0], [12, 6], [0, 6], [0, 0]], thickness: 0.15}
  - {points: [[6, 0], [6, 2.5]], thickness: 0.15}
  - {points: [[6, 3.5], [6, 6]], thickness: 0.15}
rooms:
  east_room: {polygon: [[6, 0], [12, 0], [12, 6], [6, 6]], door: [[6, 2.5], [6, 3.5]]}
places:
  home: [1.5, 1.5, 0]
  west: [3, 4]
  east: [10, 4]
  far_east: [11, 1]
  doorway: [6, 3]
