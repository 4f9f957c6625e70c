# Queries across the TurtleBot3 house as its global costmap shows it (metres, frame map).
kitchen_to_bedroom:
  start: [-3.0, 3.0]
  goal: [6.0, -3.0]
  description: from the large room through the doorway at x = 6 into the room at the lower right
left_room_to_right_room:
  start: [-6.0, -3.0]
  goal: [4.0, 3.0]
  description: out of the room at the lower left, along the hall, into the room at the upper right
