# Two 6 x 6 m rooms joined by two 1 m doors in the wall at x = 6 (south and north).
name: two_doors
units: m
walls:
  - {points: [[0, 0], [12, 0], [12, 6], [0, 6], [0, 0]], thickness: 0.15}
  - {points: [[6, 0], [6, 0.8]], thickness: 0.15}
  - {points: [[6, 1.8], [6, 4.2]], thickness: 0.15}
  - {points: [[6, 5.2], [6, 6]], thickness: 0.15}
places:
  home: [1.5, 4.5, 0]
  east: [10.5, 4.5]
  north_door: [6, 4.7]
