"""World: scenes (procedural, Matterport3D, S3DIS, ROS maps), episodes and splits (design doc, "World")."""
