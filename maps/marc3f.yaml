# The 3rd floor of the MaRC building at Georgia Tech, north-east: the Mobile Robot Lab, the Copy
# Room and the hallways where the paper's fax robot ran (Stoytchev & Arkin 2004, section 4).
# The measurements are the building's: they come from the overlay marc3f.ovl of the MissionLab
# demos of the Georgia Tech Mobile Robot Lab (SCENARIO "FaxDelivery").
#
# From here down to `aliases:` this file is the output of `missionctl import marc3f.ovl`,
# unedited (tests/test_missionlab.py checks that when the overlay is at hand). The aliases at
# the end are ours: the names the fax mission and its scenarios use (docs/missionlab.md).
#
# marc3f: converted by `missionctl import` from the MissionLab overlay marc3f.ovl (SCENARIO "FaxDelivery", SITE "MaRC Bldg. 3rd Floor, NE, Georgia Tech").
# Metres, as MissionLab's overlays are, ORIGIN added; walls are MissionLab's lines given 0.1 m of thickness.
# The comment on each line is the overlay line it came from.
# Left out (the import's warnings):
#   line 29: HALLWAY is not used (2 of them, at lines 29, 30): missionctl's planner finds the free space from the walls
#   line 42: a DOOR or Gap is not used (5 of them, at lines 42, 59, 82, 108, 179): it is on no ROOM's outline (or the room has a DOOR already): missionctl's doors belong to rooms
#   line 107: ROOM "" is named 'Rm 351' after the labelled WALL along its outline
#   line 145: ROOM "" is named 'Rm 356' after the labelled WALL along its outline
#   line 145: ROOM 'Rm 356' is left out of the map's rooms: its door (Gap at line 146) is closed by a wall, so door() and outside() could not answer
#   line 182: OBJ (objective) is not used (16 of them, at lines 182, 183, 184, 185, 186, 187, 188, 189, ...): a military control measure: MissionLab draws it, its robots do not sense it
# The overlay's own opening comment:
#   marc.ovl
name: marc3f
units: m
site: "MaRC Bldg. 3rd Floor, NE, Georgia Tech"  # line 13: SITE 'MaRC Bldg. 3rd Floor, NE, Georgia Tech'
scenario: FaxDelivery  # line 11: SCENARIO 'FaxDelivery'
bounds: [0.0, 0.0, 50.0, 50.0]  # line 9: MISSION-AREA 50 50
walls:
  - {points: [[35.9, 7.5], [37.12, 7.5]], thickness: 0.1}  # line 34: WALL
  - {points: [[30.67, 5.5], [34.4, 5.5]], thickness: 0.1}  # line 35: WALL
  - {points: [[30.67, 17.3], [30.67, 5.5]], thickness: 0.1}  # line 36: WALL
  - {points: [[34.4, 7.5], [34.4, 5.5]], thickness: 0.1}  # line 37: WALL
  - {points: [[37.12, 17.3], [37.12, 7.5]], thickness: 0.1}  # line 38: WALL
  - {points: [[30.67, 17.3], [32.09, 17.3]], thickness: 0.1}  # line 40: WALL
  - {points: [[33.56, 17.3], [37.12, 17.3]], thickness: 0.1}  # line 41: WALL
  - {points: [[34.4, 7.5], [37.12, 7.5]], thickness: 0.1}  # line 47: WALL
  - {points: [[34.4, 5.5], [37.12, 5.5]], thickness: 0.1}  # line 48: WALL
  - {points: [[34.4, 7.5], [34.4, 5.5]], thickness: 0.1}  # line 49: WALL
  - {points: [[37.12, 7.5], [37.12, 5.5]], thickness: 0.1}  # line 50: WALL
  - {points: [[26.91, 5.5], [30.67, 5.5]], thickness: 0.1}  # line 53: WALL
  - {points: [[26.91, 17.3], [26.91, 5.5]], thickness: 0.1}  # line 54: WALL
  - {points: [[30.67, 17.3], [30.67, 5.5]], thickness: 0.1}  # line 55: WALL
  - {points: [[26.91, 17.3], [28.08, 17.3]], thickness: 0.1}  # line 57: WALL
  - {points: [[29.55, 17.3], [30.67, 17.3]], thickness: 0.1}  # line 58: WALL
  - {points: [[19.29, 17.3], [26.91, 17.3]], thickness: 0.1}  # line 64: WALL 'Rm 360'
  - {points: [[19.29, 11.4], [26.91, 11.4]], thickness: 0.1}  # line 65: WALL
  - {points: [[19.29, 17.3], [19.29, 11.4]], thickness: 0.1}  # line 66: WALL
  - {points: [[26.91, 17.3], [26.91, 11.4]], thickness: 0.1}  # line 67: WALL
  - {points: [[19.29, 11.4], [26.91, 11.4]], thickness: 0.1}  # line 70: WALL 'Rm 360A'
  - {points: [[19.29, 5.5], [26.91, 5.5]], thickness: 0.1}  # line 71: WALL
  - {points: [[19.29, 11.4], [19.29, 5.5]], thickness: 0.1}  # line 72: WALL
  - {points: [[26.91, 11.4], [26.91, 5.5]], thickness: 0.1}  # line 73: WALL
  - {points: [[11.67, 17.3], [16.85, 17.3]], thickness: 0.1}  # line 77: WALL
  - {points: [[18.32, 17.3], [19.29, 17.3]], thickness: 0.1}  # line 78: WALL
  - {points: [[11.67, 5.5], [19.29, 5.5]], thickness: 0.1}  # line 79: WALL
  - {points: [[11.67, 17.3], [11.67, 5.5]], thickness: 0.1}  # line 80: WALL
  - {points: [[19.29, 17.3], [19.29, 5.5]], thickness: 0.1}  # line 81: WALL
  - {points: [[14.3, 17.3], [16.8, 17.3]], thickness: 0.1}  # line 89: WALL
  - {points: [[14.3, 16.2], [16.8, 16.2]], thickness: 0.1}  # line 90: WALL
  - {points: [[14.3, 17.3], [14.3, 16.2]], thickness: 0.1}  # line 91: WALL
  - {points: [[16.8, 17.3], [16.8, 16.2]], thickness: 0.1}  # line 92: WALL
  - {points: [[3.75, 17.3], [11.67, 17.3]], thickness: 0.1}  # line 95: WALL 'Rm 358'
  - {points: [[3.75, 5.5], [11.67, 5.5]], thickness: 0.1}  # line 96: WALL
  - {points: [[3.75, 17.3], [3.75, 5.5]], thickness: 0.1}  # line 97: WALL
  - {points: [[11.67, 17.3], [11.67, 5.5]], thickness: 0.1}  # line 98: WALL
  - {points: [[30.67, 23.4], [34.53, 23.4]], thickness: 0.1}  # line 101: WALL 'Rm 351'
  - {points: [[30.67, 23.4], [30.67, 18.95]], thickness: 0.1}  # line 102: WALL
  - {points: [[34.53, 23.4], [34.53, 18.95]], thickness: 0.1}  # line 103: WALL
  - {points: [[30.67, 18.95], [32.09, 18.95]], thickness: 0.1}  # line 104: WALL
  - {points: [[33.56, 18.95], [34.53, 18.95]], thickness: 0.1}  # line 105: WALL
  - {points: [[23.7, 23.4], [30.67, 23.4]], thickness: 0.1}  # line 112: WALL 'Rm 352'
  - {points: [[23.7, 18.95], [30.67, 18.95]], thickness: 0.1}  # line 113: WALL
  - {points: [[23.7, 23.4], [23.7, 18.95]], thickness: 0.1}  # line 114: WALL
  - {points: [[30.67, 23.4], [30.67, 18.95]], thickness: 0.1}  # line 115: WALL
  - {points: [[19.29, 23.4], [23.7, 23.4]], thickness: 0.1}  # line 118: WALL 'Rm 353'
  - {points: [[19.29, 18.95], [23.7, 18.95]], thickness: 0.1}  # line 119: WALL
  - {points: [[19.29, 23.4], [19.29, 18.95]], thickness: 0.1}  # line 120: WALL
  - {points: [[23.7, 23.4], [23.7, 18.95]], thickness: 0.1}  # line 121: WALL
  - {points: [[15.6, 23.4], [19.29, 23.4]], thickness: 0.1}  # line 124: WALL 'Rm 354'
  - {points: [[15.6, 18.95], [19.29, 18.95]], thickness: 0.1}  # line 125: WALL
  - {points: [[15.6, 23.4], [15.6, 18.95]], thickness: 0.1}  # line 126: WALL
  - {points: [[19.29, 23.4], [19.29, 18.95]], thickness: 0.1}  # line 127: WALL
  - {points: [[11.67, 23.4], [15.6, 23.4]], thickness: 0.1}  # line 130: WALL 'Rm 355'
  - {points: [[11.67, 18.95], [15.6, 18.95]], thickness: 0.1}  # line 131: WALL
  - {points: [[11.67, 23.4], [11.67, 18.95]], thickness: 0.1}  # line 132: WALL
  - {points: [[15.6, 23.4], [15.6, 18.95]], thickness: 0.1}  # line 133: WALL
  - {points: [[0.0, 23.4], [11.67, 23.4]], thickness: 0.1}  # line 136: WALL 'Rm 357'
  - {points: [[3.75, 22.4], [4.4, 22.4]], thickness: 0.1}  # line 137: WALL
  - {points: [[3.75, 23.4], [3.75, 22.4]], thickness: 0.1}  # line 138: WALL
  - {points: [[4.4, 22.4], [4.4, 18.95]], thickness: 0.1}  # line 139: WALL
  - {points: [[11.67, 23.4], [11.67, 18.95]], thickness: 0.1}  # line 140: WALL
  - {points: [[4.4, 18.95], [8.975, 18.95]], thickness: 0.1}  # line 141: WALL
  - {points: [[10.475, 18.95], [11.67, 18.95]], thickness: 0.1}  # line 142: WALL
  - {points: [[7.95, 23.4], [11.67, 23.4]], thickness: 0.1}  # line 143: WALL 'Rm 356'
  - {points: [[7.95, 23.4], [7.95, 18.95]], thickness: 0.1}  # line 144: WALL
  - {points: [[8.975, 18.95], [10.475, 18.95]], thickness: 0.1}  # line 148: WALL
  - {points: [[42.15, 23.4], [48.6, 23.4]], thickness: 0.1}  # line 152: WALL 'Rm 371'
  - {points: [[42.15, 18.95], [48.6, 18.95]], thickness: 0.1}  # line 153: WALL
  - {points: [[42.15, 23.4], [42.15, 18.95]], thickness: 0.1}  # line 154: WALL
  - {points: [[48.6, 23.4], [48.6, 18.95]], thickness: 0.1}  # line 155: WALL
  - {points: [[39.51, 17.3], [48.6, 17.3]], thickness: 0.1}  # line 158: WALL
  - {points: [[39.51, 5.5], [48.6, 5.5]], thickness: 0.1}  # line 159: WALL
  - {points: [[39.51, 17.3], [39.51, 5.5]], thickness: 0.1}  # line 160: WALL
  - {points: [[48.6, 17.3], [48.6, 5.5]], thickness: 0.1}  # line 161: WALL
  - {points: [[0.0, 23.3], [34.53, 23.3]], thickness: 0.1}  # line 165: WALL
  - {points: [[42.15, 23.3], [48.6, 23.3]], thickness: 0.1}  # line 167: WALL
  - {points: [[0.0, 18.95], [4.4, 18.95]], thickness: 0.1}  # line 168: WALL
  - {points: [[0.0, 18.9], [3.75, 18.9]], thickness: 0.1}  # line 169: WALL
  - {points: [[34.53, 19.1], [42.15, 19.1]], thickness: 0.1}  # line 170: WALL
  - {points: [[34.53, 18.95], [42.15, 18.95]], thickness: 0.1}  # line 171: WALL 'East Entry'
  - {points: [[3.75, 18.95], [3.75, 0.0]], thickness: 0.1}  # line 172: WALL
  - {points: [[3.6, 18.95], [3.6, 0.0]], thickness: 0.1}  # line 173: WALL
  - {points: [[34.4, 23.4], [34.4, 18.95]], thickness: 0.1}  # line 174: WALL
  - {points: [[42.3, 23.4], [42.3, 18.95]], thickness: 0.1}  # line 175: WALL
  - {points: [[34.53, 5.5], [34.53, 0.0]], thickness: 0.1}  # line 176: WALL
  - {points: [[42.15, 5.5], [42.15, 0.0]], thickness: 0.1}  # line 177: WALL
places:
  StartPlace: [17.66, 14.86]  # line 22: PP 'StartPlace'
  P1: [28.8, 14.0]  # line 24: PP 'P1'
  P2: [17.66, 12.52]  # line 25: PP 'P2'
  P3: [13.58, 12.52]  # line 26: PP 'P3'
rooms:
  "Rm 362": {polygon: [[37.12, 17.3], [37.12, 5.5], [30.67, 5.5], [30.67, 17.3]], door: [[32.09, 17.3], [33.56, 17.3]]}  # line 39: ROOM 'Rm 362', door from the DOOR at line 43
  "Copy Room": {polygon: [[30.67, 17.3], [30.67, 5.5], [26.91, 5.5], [26.91, 17.3]], door: [[28.08, 17.3], [29.55, 17.3]]}  # line 56: ROOM 'Copy Room', door from the DOOR at line 60
  "Mobile Robotics Lab": {polygon: [[19.29, 17.3], [19.29, 5.5], [11.67, 5.5], [11.67, 17.3]], door: [[16.85, 17.3], [18.32, 17.3]]}  # line 83: ROOM 'Mobile Robotics Lab', door from the DOOR at line 84
  "Rm 351": {polygon: [[30.67, 18.95], [30.67, 23.4], [34.53, 23.4], [34.53, 18.95]], door: [[32.09, 18.95], [33.56, 18.95]]}  # line 107: ROOM, door from the DOOR at line 109
aliases:                  # ours, not the overlay's: the fax mission's names for the overlay's
  home: StartPlace        # the robot's start in the Mobile Robot Lab (its charging place)
  fax_room: {place: P1, room: Copy Room}   # the fax machine's room; P1 is inside it
