"""What a plan is written out as for other tools: a Gazebo world and its velocity commands
(gazebo), a rosbag2 bag of the plan and its physics run (rosbag)."""
